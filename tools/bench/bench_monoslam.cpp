// MonoSLAM filter time per frame against map size (25 .. 400 inverse-scaling features, 30
// observed a frame; and 50 features with 10 observed), with a dense matrix product of the
// covariance update's size measured in the same run as the baseline, and the growth exponent
// from a log-log fit. The series uses the 4-parameter world form, the size of a map whose
// features have been converted (the steady state); the rows marked anchored keep every
// feature in its 7-parameter anchored form (a map of young features, the worst case).
// BM_RoomStatic: the whole filter (predict, update, feature management) over the first 5 s of
// scenarios/room_static.yaml (run 0's measurements, simulated once), per way of initialising
// features, as a ratio to the default anchored inverse scaling measured in the same run.
// BM_MonoSlamRansacVsGating: the frame time of 1-point RANSAC over that of gating, both
// measured in the same benchmark on the same frames.
#include <algorithm>
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "sim/estimator_factory.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulated_run.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"

namespace {


// N points on a fronto-parallel grid 4 m ahead of a camera at the origin looking along +z
// (camera frame = world frame), all inside the image.
std::vector<Eigen::Vector3d> gridPoints(int n) {
  std::vector<Eigen::Vector3d> p;
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (int i = 0; i < n; ++i)
    p.emplace_back(-2.0 + 4.0 * (i % side + 0.5) / side, -1.5 + 3.0 * (i / side + 0.5) / side, 4.0 + 0.01 * (i % 7));
  return p;
}

slam::Frame frameOf(const slam::Pinhole& cam, const std::vector<Eigen::Vector3d>& pts, int first, int count,
                    int index) {
  slam::Frame f;
  f.index = index;
  f.t = index / 30.0;
  for (int k = 0; k < count; ++k) {
    const int i = (first + k) % static_cast<int>(pts.size());
    f.features.push_back({i, slam::project(cam, pts[static_cast<std::size_t>(i)]), 1.0});
  }
  std::sort(f.features.begin(), f.features.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return f;
}

// The filter of the grid benchmarks: every one of the n_features points mapped at once (one
// grid cell each), never deleted (the map size is what is measured).
slam::MonoSlamOptions gridMapOptions(int n_features, bool anchored) {
  slam::MonoSlamOptions o;
  o.max_landmarks = n_features;
  o.max_new_per_frame = n_features;
  o.min_matched = n_features + 1;
  o.grid_cols = 40;
  o.grid_rows = 30;
  o.judge_after = 1 << 30;
  o.anchor_inverse_scaling = anchored;  // the grid gives no parallax: anchored features stay anchored
  return o;
}

void BM_MonoSlamFrame(benchmark::State& state) {
  const int n_features = static_cast<int>(state.range(0));
  const int observed = static_cast<int>(state.range(1));
  const bool anchored = state.range(2) != 0;
  slam::Pinhole cam;
  const auto pts = gridPoints(n_features);
  const slam::MonoSlamOptions o = gridMapOptions(n_features, anchored);
  slam::MonoSlam::InitialCamera ic;
  slam::MonoSlam filter(cam, o, ic);
  // Fill the map: the first frames see every point.
  for (int k = 0; k < 4 && static_cast<int>(filter.landmarks().size()) < n_features; ++k) {
    filter.predict(k / 30.0);
    filter.update(frameOf(cam, pts, 0, n_features, k));
  }
  const int mapped = static_cast<int>(filter.landmarks().size());
  const int n = filter.state().dim();
  // Baseline: a dense product of the size of the covariance update, n x M times M x n,
  // M = 2 x observed rows.
  const int M = 2 * observed;
  const Eigen::MatrixXd A = Eigen::MatrixXd::Constant(n, M, 0.5), B = Eigen::MatrixXd::Constant(M, n, 0.25);
  Eigen::MatrixXd C(n, n);
  const auto t0 = std::chrono::steady_clock::now();
  int reps = 0;
  do {
    C.noalias() = A * B;
    benchmark::DoNotOptimize(C.data());
    ++reps;
  } while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(200));
  const double product_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;

  int k = 4;
  for (auto _ : state) {
    filter.predict(k / 30.0);
    filter.update(frameOf(cam, pts, (k * 7) % n_features, observed, k));
    ++k;
    benchmark::DoNotOptimize(filter.report().matched);
  }
  state.counters["features"] = mapped;
  state.counters["state_dim"] = n;
  state.counters["dense_product_us"] = product_s * 1e6;
  state.counters["observed"] = observed;
  state.counters["anchored"] = anchored;
}

// The room_static run the scenario benchmark replays: measurements of every frame of 5 s,
// the first true camera, the target's true points, the scenario's filter options.
struct RoomRun {
  sim::Scenario scenario;
  std::vector<slam::Frame> frames;
  sim::CameraState start;
  std::vector<Eigen::Vector3d> target;
};

const RoomRun& roomRun() {
  static const RoomRun r = [] {
    RoomRun out;
    sim::LoadResult lr =
        sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml", {"duration=5"});
    if (!lr.ok()) std::abort();
    out.scenario = *lr.scenario;
    sim::SimulatedRun run(out.scenario, 0);
    while (!run.done()) {
      run.next();  // the first call gives frame 0
      if (out.frames.empty()) {
        out.start = run.camera();
        for (int i = 0; i < run.ids().targets; ++i) out.target.push_back(run.staticPoint(i));
      }
      out.frames.push_back(run.measurements());
    }
    return out;
  }();
  return r;
}

// 0 anchored inverse scaling (the baseline), 1 inverse scaling world form, 2 inverse depth,
// 3 undelayed XYZ, 4 particle XYZ.
void BM_RoomStatic(benchmark::State& state) {
  const RoomRun& rr = roomRun();
  const int variant = static_cast<int>(state.range(0));
  slam::MonoSlamOptions o = sim::resolveEstimatorConfig(rr.scenario.estimator).monoslam;
  const slam::LandmarkKind kinds[] = {slam::LandmarkKind::InverseScaling, slam::LandmarkKind::InverseScaling,
                                      slam::LandmarkKind::InverseDepth, slam::LandmarkKind::Xyz,
                                      slam::LandmarkKind::Xyz};
  o.landmark = kinds[variant];
  o.anchor_inverse_scaling = variant == 0;
  o.particle_depth_init = variant == 4;
  slam::MonoSlam::InitialCamera ic;
  ic.t0 = rr.start.t;
  ic.T_wc = rr.start.T_wc;
  ic.v_w = rr.start.v_w;
  ic.omega_c = rr.start.omega_c;
  for (auto _ : state) {
    slam::MonoSlam f(rr.scenario.camera.intrinsics, o, ic);
    for (std::size_t i = 0; i < rr.target.size(); ++i)
      f.addKnownLandmark(static_cast<int>(i), rr.target[i], 1e-6 * Eigen::Matrix3d::Identity());
    for (const slam::Frame& fr : rr.frames) {
      f.predict(fr.t);
      f.update(fr);
    }
    benchmark::DoNotOptimize(f.report().landmarks);
  }
  state.counters["room_variant"] = variant;
  state.counters["frames"] = static_cast<double>(rr.frames.size());
}

// 1-point RANSAC against gating, in one benchmark: two filters with the same map (100
// world-form features, 30 observed a frame) are given the same frames, each frame to the
// gating filter and then to the RANSAC one, each timed on its own; the ratio of the two
// sums is the cost of RANSAC per frame relative to gating on the same machine at the same
// moment. Measurements with 1 px noise (seeded); range(0): percent of them moved 3.6 px
// (every k-th), outliers inside the gate of the converged map (chi-square about 12 < 13.8)
// but not within the rescue's 9.2, so RANSAC draws several hypotheses and rejects them.
void BM_MonoSlamRansacVsGating(benchmark::State& state) {
  const int outlier_percent = static_cast<int>(state.range(0));
  const int n_features = 100, observed = 30;
  slam::Pinhole cam;
  const auto pts = gridPoints(n_features);
  const slam::MonoSlamOptions o = gridMapOptions(n_features, false);
  slam::MonoSlam::InitialCamera ic;
  slam::MonoSlamOptions orr = o;
  orr.update_method = slam::MonoSlamOptions::UpdateMethod::OnePointRansac;
  orr.ransac_seed = 1;
  slam::MonoSlam gating(cam, o, ic), ransac(cam, orr, ic);
  for (int k = 0; k < 4; ++k) {
    for (slam::MonoSlam* f : {&gating, &ransac}) {
      f->predict(k / 30.0);
      f->update(frameOf(cam, pts, 0, n_features, k));
    }
  }
  const int every = outlier_percent > 0 ? std::max(1, 100 / outlier_percent) : 0;
  double gating_s = 0.0, ransac_s = 0.0;
  long hypotheses = 0, frames = 0, gating_fused = 0, ransac_fused = 0;
  int k = 4;
  slam::Rng noise(2026);
  for (auto _ : state) {
    slam::Frame f = frameOf(cam, pts, (k * 7) % n_features, observed, k);
    for (std::size_t i = 0; i < f.features.size(); ++i) {
      f.features[i].uv += Eigen::Vector2d(noise.normal(), noise.normal());
      if (every > 0 && static_cast<int>(i) % every == every - 1) f.features[i].uv += Eigen::Vector2d(2.88, -2.16);
    }
    for (slam::MonoSlam* filter : {&gating, &ransac}) {
      const auto t0 = std::chrono::steady_clock::now();
      filter->predict(k / 30.0);
      filter->update(f);
      const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      (filter == &gating ? gating_s : ransac_s) += dt;
    }
    hypotheses += ransac.report().hypotheses;
    gating_fused += gating.report().matched;
    ransac_fused += ransac.report().matched;
    ++frames;
    ++k;
    benchmark::DoNotOptimize(ransac.report().matched);
  }
  state.counters["gating_us"] = 1e6 * gating_s / static_cast<double>(frames);
  state.counters["ransac_us"] = 1e6 * ransac_s / static_cast<double>(frames);
  state.counters["ransac_over_gating"] = ransac_s / gating_s;
  state.counters["hypotheses"] = static_cast<double>(hypotheses) / static_cast<double>(frames);
  state.counters["state_dim"] = gating.state().dim();
  state.counters["gating_fused"] = static_cast<double>(gating_fused) / static_cast<double>(frames);
  state.counters["ransac_fused"] = static_cast<double>(ransac_fused) / static_cast<double>(frames);
}

// Console output plus the ratio of each frame time to its dense product and the growth
// exponent of frame time against map size (least squares on log-log).
class FitReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      if (!r.counters.count("features")) continue;  // BM_MonoSlamRansacVsGating: its own counters
      const double seconds = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
      if (r.counters.count("room_variant")) {
        // CPU time: the 2-core machine is shared, and a frame of this filter is single-threaded.
        const double cpu = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
        room_.push_back({static_cast<int>(r.counters.at("room_variant")), cpu / r.counters.at("frames")});
        continue;
      }
      rows_.push_back({r.counters.at("features"), r.counters.at("observed"), r.counters.at("state_dim"),
                       seconds * 1e9, r.counters.at("dense_product_us") * 1e3, r.counters.at("anchored") != 0});
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%10s %10s %10s %10s %16s %18s %10s\n", "features", "observed", "form", "state", "frame [us]",
                "dense product [us]", "ratio");
    double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
    for (const Row& r : rows_) {
      std::printf("%10.0f %10.0f %10s %10.0f %16.1f %18.1f %10.2f\n", r.features, r.observed,
                  r.anchored ? "anchored" : "world", r.dim, r.frame_ns / 1e3, r.product_ns / 1e3,
                  r.frame_ns / r.product_ns);
      if (r.observed != 30 || r.anchored) continue;  // the fit is over the map-size series
      const double x = std::log(r.dim), y = std::log(r.frame_ns);
      sx += x, sy += y, sxx += x * x, sxy += x * y, m += 1;
    }
    if (m >= 2)
      std::printf("growth exponent of frame time in the state size (log-log fit): %.2f\n",
                  (m * sxy - sx * sy) / (m * sxx - sx * sx));
    static const char* names[] = {"inverse scaling, anchored (baseline)", "inverse scaling, world form",
                                  "inverse depth", "xyz (undelayed)", "particle xyz (delayed)"};
    double base = 0.0;
    for (const auto& [v, s] : room_)
      if (v == 0) base = s;
    if (!room_.empty()) std::printf("\nroom_static, 5 s, run 0: filter CPU time per frame, ratio to anchored\n");
    for (const auto& [v, s] : room_)
      std::printf("%-40s %10.1f us %8.2f\n", names[v], s * 1e6, base > 0 ? s / base : NAN);
  }

 private:
  struct Row {
    double features, observed, dim, frame_ns, product_ns;
    bool anchored;
  };
  std::vector<Row> rows_;
  std::vector<std::pair<int, double>> room_;  // (variant, seconds per frame)
};

}  // namespace

// Map-size series with 30 observed features, and the size of the reference MATLAB toolbox
// figure (about 50 mapped points, 10 updates a frame).
BENCHMARK(BM_MonoSlamFrame)
    ->Args({25, 30, 0})->Args({50, 30, 0})->Args({100, 30, 0})->Args({200, 30, 0})->Args({400, 30, 0})
    ->Args({50, 10, 0})->Args({50, 10, 1})->Args({100, 30, 1})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RoomStatic)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

BENCHMARK(BM_MonoSlamRansacVsGating)->Arg(0)->Arg(20)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  FitReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
