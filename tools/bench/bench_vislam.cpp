// Visual-inertial EKF (Slam mode) time per frame against the number of landmarks in the state
// (100 .. 800, every one observed each frame, the bounded map's steady state), with the dense
// product of the covariance update's size (n x 3N times 3N x n, n = 6 + 3N) measured in the
// same run as the baseline.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <filesystem>

#include "sim/vislam/vislam_run.hpp"
#include "slam/vislam/vislam_ekf.hpp"

namespace {

slam::StereoRig rig() {
  slam::StereoRig r;
  r.fx = r.fy = 500;
  r.cx = 320;
  r.cy = 240;
  r.b = 0.5;
  r.width = 640;
  r.height = 480;
  return r;  // camera = IMU frame
}

// N points on a grid 6 m ahead, all in view.
slam::StereoFrame frameOf(const slam::StereoRig& r, int n, int index) {
  slam::StereoFrame f;
  f.index = index;
  f.t = 0.1 * (index + 1);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const slam::SE3 T{slam::Mat3::Identity(), slam::Vec3(0, 0, 0.0)};
  for (int i = 0; i < n; ++i) {
    const slam::Vec3 m(-3.0 + 6.0 * (i % side + 0.5) / side, -2.0 + 4.0 * (i / side + 0.5) / side, 6.0 + 0.01 * (i % 7));
    f.features.push_back({i, slam::stereoProject(r, T, m), 1.0});
  }
  return f;
}

// Seconds of one dense product (rows x inner) times (inner x cols), averaged over 300 ms: the
// baseline each case measures in its own run.
double denseProductSeconds(int rows, int inner, int cols) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(rows, inner, 0.5), B = Eigen::MatrixXd::Constant(inner, cols, 0.25);
  Eigen::MatrixXd C(rows, cols);
  const auto t0 = std::chrono::steady_clock::now();
  int reps = 0;
  do {
    C.noalias() = A * B;
    benchmark::DoNotOptimize(C.data());
    ++reps;
  } while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(300));
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
}

// Arg 0: landmarks N; arg 1: 0 XYZ landmarks (body error form), 1 anchored inverse depth with
// the invariant error form (its state also holds the anchor poses, 6 rows per frame that added
// landmarks).
void BM_VislamFrame(benchmark::State& state) {
  const int n_landmarks = static_cast<int>(state.range(0));
  slam::VislamOptions o;
  if (state.range(1)) {
    o.landmarks = slam::VislamLandmarks::AnchoredInverseDepth;
    o.error_form = slam::VislamErrorForm::Invariant;  // the anchored form needs it
  }
  o.max_landmarks = n_landmarks;
  o.grid_cols = 40;
  o.grid_rows = 30;
  slam::VislamEkf::InitialPose init;
  slam::VislamEkf ekf(rig(), o, init);
  int k = 0;
  for (; k < 20 && static_cast<int>(ekf.stateIds().size()) < n_landmarks; ++k) ekf.process({0.1 * (k + 1), 0, frameOf(rig(), n_landmarks, k)});
  const int n = ekf.dim();
  const int M = 3 * static_cast<int>(ekf.stateIds().size());
  const double product_s = denseProductSeconds(n, M, n);
  for (auto _ : state) {
    ekf.process({0.1 * (k + 1), 0, frameOf(rig(), n_landmarks, k)});
    ++k;
    benchmark::DoNotOptimize(ekf.report().matched);
  }
  state.counters["landmarks"] = static_cast<double>(ekf.stateIds().size());
  state.counters["matched"] = ekf.report().matched;
  state.counters["state_dim"] = n;
  state.counters["dense_product_ms"] = product_s * 1e3;
}

// The whole KITTI 07 drive (0027.npz, 1106 frames) as `slambot vislam` runs it (invariant
// form, at most 200 landmarks, W from the data, 1.5 px), filter time per frame; the baseline
// in the same run is one dense product of the XYZ state's size (606 x 606 times 606 x 606).
// Arg 1: the defaults of `slambot vislam` (anchored inverse-depth landmarks, trapezoidal twist;
// their state also holds the anchors); arg 0: XYZ landmarks and the hold. Second arg: the
// landmark cap N (`--features`); the drive's frames see 25-120 features and a landmark leaves
// after 10 frames unseen, so the state holds fewer than N once N passes what the drive keeps
// (counter mean_landmarks). The baseline's size follows N (6 + 3N).
void BM_VislamKitti07(benchmark::State& state) {
  const std::string path = SLAMBOT_SOURCE_DIR "/../shared/external/vislam/0027.npz";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("shared/external/vislam/0027.npz not found beside the checkout");
    return;
  }
  static const sim::VislamDataset data = sim::loadVislamNpz(path);
  sim::VislamRunOptions o;
  o.filter.error_form = slam::VislamErrorForm::Invariant;
  o.filter.max_depth = 60.0;
  o.filter.W = sim::estimateVelocityNoise(data).W();
  o.pixel_sigma = 1.5;
  o.filter.max_landmarks = static_cast<int>(state.range(1));
  if (state.range(0) == 1) {
    o.filter.landmarks = slam::VislamLandmarks::AnchoredInverseDepth;
    o.filter.twist_integration = slam::VislamTwistIntegration::Trapezoid;
  }
  const int n = 6 + 3 * o.filter.max_landmarks;
  const double product_ms = 1e3 * denseProductSeconds(n, n, n);
  double filter_s = 0.0;
  std::size_t frames = 0;
  double landmarks = 0.0;
  for (auto _ : state) {
    const sim::VislamRunResult r = sim::runVislamDataset(data, o);
    filter_s += r.seconds;
    frames += r.frames.size();
    for (const sim::VislamFrame& f : r.frames) landmarks += f.report.landmarks;
    benchmark::DoNotOptimize(r.frames.back().T_wi.t.x());
  }
  const double ms_per_frame = 1e3 * filter_s / static_cast<double>(frames);
  state.counters["filter_ms_per_frame"] = ms_per_frame;
  state.counters["dense_product_ms"] = product_ms;
  state.counters["frame_over_product"] = ms_per_frame / product_ms;
  state.counters["mean_landmarks"] = landmarks / static_cast<double>(frames);
  state.counters["faster_than_data_rate"] = (data.t.back() - data.t.front()) / (filter_s / state.iterations());
}

}  // namespace

BENCHMARK(BM_VislamKitti07)
    ->Args({0, 200})
    ->Args({1, 100})
    ->Args({1, 200})
    ->Args({1, 400})
    ->Args({1, 800})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_VislamFrame)
    ->ArgsProduct({{100, 200, 400, 800}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
