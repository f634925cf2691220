// Classification throughput: the classifier's cost per feature-frame (observe, decisions
// included, independent and correlated rays), single decisions (ray bundle of 3 rays,
// independent and correlated; the epipolar test), and frames per second of MonoSLAMBOT with
// about 100 map features and 20 moving ones. Baseline, measured in the same run: a dense 6x6
// covariance propagation J P J^T (what one viewing ray's covariance costs).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <memory>
#include <vector>

#include "ratio_reporter.hpp"
#include "slam/classify/feature_classifier.hpp"
#include "slam/geometry/epipolar.hpp"
#include "slam/geometry/ray_bundle.hpp"
#include "slam/geometry/viewing_ray.hpp"
#include "slam/monoslambot/monoslambot.hpp"
#include "slam/util/rng.hpp"

namespace {

slam::Pinhole camera() {
  slam::Pinhole c;
  c.fx = c.fy = 500.0;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  return c;
}

// Camera at frame k: translating along x at 0.3 m/s (30 Hz), looking along +z, with a small
// sway so that the motion is not exactly linear.
slam::SE3 pose(int k) {
  slam::SE3 T;
  const double t = k / 30.0;
  T.t = Eigen::Vector3d(0.3 * t, 0.02 * std::sin(2.0 * t), 0.01 * std::cos(1.3 * t));
  return T;
}

slam::Mat6 poseCov() {
  slam::Mat6 P = slam::Mat6::Identity() * 1e-6;
  P.bottomRightCorner<3, 3>() *= 4.0;
  return P;
}

void BM_CovariancePropagation6(benchmark::State& state) {
  slam::Mat6 J = slam::Mat6::Identity(), P = slam::Mat6::Identity();
  J(0, 3) = 0.1;
  for (auto _ : state) {
    P = J * P * J.transpose();
    P *= 0.999;
    benchmark::DoNotOptimize(P.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// One observe() per feature and frame for 100 static features until all are decided, then a
// fresh classifier; state.range(0): 0 independent rays (known camera), 1 with pose covariance.
void BM_ClassifierObserve(benchmark::State& state) {
  const slam::Pinhole cam = camera();
  slam::Rng rng(5);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 100; ++i) points.emplace_back(rng.uniform(-2, 4), rng.uniform(-1.5, 1.5), rng.uniform(3, 8));
  const slam::Mat6 P = state.range(0) ? poseCov() : slam::Mat6::Zero();
  slam::ClassifierOptions o;
  auto c = std::make_unique<slam::FeatureClassifier>(cam, o);
  int k = 0;
  long observed = 0;
  for (auto _ : state) {
    if (k == 120) {
      state.PauseTiming();
      c = std::make_unique<slam::FeatureClassifier>(cam, o);
      k = 0;
      state.ResumeTiming();
    }
    const slam::SE3 T = pose(k);
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d p_c = T.R.transpose() * (points[static_cast<std::size_t>(i)] - T.t);
      c->observe(i, k, T, P, slam::project(cam, p_c) + Eigen::Vector2d(0.3, -0.2), 1.0);
      ++observed;
    }
    ++k;
  }
  state.SetItemsProcessed(observed);
}

struct Rays {
  std::vector<slam::UncertainLine> lines;
  std::vector<slam::Vec6> L;
  Eigen::MatrixXd cov;
};

Rays threeRays() {
  const slam::Pinhole cam = camera();
  const Eigen::Vector3d p(0.5, 0.2, 5.0);
  Rays r;
  r.cov = Eigen::MatrixXd::Zero(18, 18);
  for (int i = 0; i < 3; ++i) {
    const slam::SE3 T = pose(20 * i);
    const Eigen::Vector2d uv = slam::project(cam, T.R.transpose() * (p - T.t)) + Eigen::Vector2d(0.2 * i, -0.3);
    r.lines.push_back(slam::viewingRay(cam, T, poseCov(), uv, 1.0));
    r.L.push_back(r.lines.back().L);
    r.cov.block<6, 6>(6 * i, 6 * i) = r.lines.back().cov;
  }
  // The joint covariance is block-diagonal here; the correlated solver's cost does not depend
  // on the values.
  return r;
}

void BM_RayBundle3(benchmark::State& state) {
  const Rays r = threeRays();
  for (auto _ : state) benchmark::DoNotOptimize(slam::intersectRays(r.lines).T);
  state.SetItemsProcessed(state.iterations());
}

void BM_RayBundle3Correlated(benchmark::State& state) {
  const Rays r = threeRays();
  for (auto _ : state) benchmark::DoNotOptimize(slam::intersectCorrelatedRays(r.L, r.cov).T);
  state.SetItemsProcessed(state.iterations());
}

void BM_Epipolar(benchmark::State& state) {
  const slam::Pinhole cam = camera();
  const Eigen::Vector3d p(0.5, 0.2, 5.0);
  const slam::SE3 A = pose(0), B = pose(30);
  const Eigen::Vector2d a = slam::project(cam, A.R.transpose() * (p - A.t)), b = slam::project(cam, B.R.transpose() * (p - B.t));
  for (auto _ : state) benchmark::DoNotOptimize(slam::epipolarTest(cam, A, poseCov(), a, B, poseCov(), b, 1.0).T);
  state.SetItemsProcessed(state.iterations());
}

// MonoSLAMBOT on a synthetic scene: 300 static points 5-7 m ahead and 20 points swinging
// about 3-4 m ahead, half of them falling behind the camera; the filter keeps up to 100 map
// features (measured: 100 mapped, 28 trackers on average; the scene has no known target, so
// the gauge drifts and some static features end up tracked). Frames are made ahead (not
// timed); each iteration is one process() call. Counters: map features and trackers.
void BM_MonoSlamBotFrame(benchmark::State& state) {
  const slam::Pinhole cam = camera();
  const int frames = 600;
  slam::Rng rng(9);
  std::vector<Eigen::Vector3d> statics, movers;
  for (int i = 0; i < 300; ++i) statics.emplace_back(rng.uniform(-3, 9), rng.uniform(-2, 2), rng.uniform(5, 7));
  for (int i = 0; i < 20; ++i) movers.emplace_back(rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 0.5), rng.uniform(3, 4));
  std::vector<slam::Frame> seq(frames);
  for (int k = 0; k < frames; ++k) {
    const slam::SE3 T = pose(k);
    seq[k].index = k;
    seq[k].t = k / 30.0;
    auto add = [&](int id, const Eigen::Vector3d& p_w) {
      const Eigen::Vector3d p_c = T.R.transpose() * (p_w - T.t);
      if (p_c.z() < 0.5) return;
      const Eigen::Vector2d uv = slam::project(cam, p_c) + Eigen::Vector2d(rng.normal(), rng.normal());
      if (slam::inImage(cam, uv, 5.0)) seq[k].features.push_back({id, uv, 1.0});
    };
    for (int i = 0; i < 300; ++i) add(i, statics[static_cast<std::size_t>(i)]);
    for (int i = 0; i < 20; ++i) {
      // Each mover stays in view, following the camera along x on average while it swings
      // about (up to 0.5 m/s relative to the camera, never parallel to its motion for long).
      const double t = seq[k].t;
      Eigen::Vector3d p = movers[static_cast<std::size_t>(i)];
      p.x() += 0.3 * t + 0.6 * std::sin(0.7 * t + i) - 0.15 * t * (i % 2);
      p.y() += 0.4 * std::cos(0.5 * t + 2 * i);
      p.z() += 0.3 * std::sin(0.4 * t + 3 * i);
      add(1000 + i, p);
    }
  }
  slam::MonoSlamBotOptions o;
  o.slam.max_landmarks = 100;
  o.slam.min_matched = 100;
  o.slam.max_new_per_frame = 20;
  o.slam.grid_cols = 16;
  o.slam.grid_rows = 12;
  o.slam.consistency_window = 8;
  slam::MonoSlam::InitialCamera ic;
  ic.v_w = Eigen::Vector3d(0.3, 0, 0);
  auto make = [&]() {
    auto b = std::make_unique<slam::MonoSlamBot>(cam, o, ic);
    // Warm up to the steady state: the map filled, the movers tracked (not timed).
    for (int k = 0; k < 200; ++k) b->process(seq[static_cast<std::size_t>(k)]);
    return b;
  };
  auto bot = make();
  int k = 200;
  double landmarks = 0.0, trackers = 0.0;
  long n = 0;
  for (auto _ : state) {
    if (k == frames) {
      state.PauseTiming();
      bot = make();
      k = 200;
      state.ResumeTiming();
    }
    bot->process(seq[static_cast<std::size_t>(k)]);
    landmarks += bot->slam().report().landmarks;
    trackers += bot->trackers().size();
    ++n;
    ++k;
  }
  state.SetItemsProcessed(n);
  state.counters["map_features"] = landmarks / static_cast<double>(n);
  state.counters["trackers"] = trackers / static_cast<double>(n);
  state.counters["diverged"] = bot->diverged() ? 1 : 0;
}

}  // namespace

BENCHMARK(BM_CovariancePropagation6);
BENCHMARK(BM_ClassifierObserve)->Arg(0)->Arg(1);
BENCHMARK(BM_RayBundle3);
BENCHMARK(BM_RayBundle3Correlated);
BENCHMARK(BM_Epipolar);
BENCHMARK(BM_MonoSlamBotFrame)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_CovariancePropagation6"); }
