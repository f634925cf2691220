// Per-frame cost of MonoSLAM in bounded local maps (slam/localmaps/, docs/localmaps.md)
// against the number of closed local maps (1, 5, 20, 50 with 100 features each), beside one
// full EKF holding the same total number of features (as far as its cost allows), with the
// growth exponents fitted on log-log and every time also given as a ratio to the baseline
// measured in this run: the full EKF with 100 features (one local map's worth).
//
// The scene is synthetic and noise-free: a camera moving at 1 m/s (30 Hz) along a straight
// corridor, looking along it, with points on both side walls every 0.25 m; a point is
// measured when it is between 0.5 m and 12 m ahead and inside the image. Setting up 50 maps
// takes a few thousand frames, which are not timed; each timed iteration is the next frame
// (closings and joinings in the timed frames are counted: the cost is amortised). The series
// "<method>_local" is the local filter's share of the same frames (wall time inside
// LocalMapsEstimator less the global level's).
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "slam/localmaps/local_maps_estimator.hpp"
#include "slam/monoslam/monoslam.hpp"

namespace {

constexpr double kRate = 30.0, kSpeed = 1.0;

struct Corridor {
  std::vector<Eigen::Vector3d> points;
  Corridor() {
    for (int i = 0; i < 40000; ++i) {
      const double x = 1.0 + 0.125 * (i / 2);  // two walls, 8 points a metre each
      const double y = (i % 2) ? 1.6 : -1.6;
      const double z = 0.4 + 2.2 * std::fmod(0.618034 * i, 1.0);
      points.emplace_back(x, y, z);
    }
  }
};

const Corridor& corridor() {
  static const Corridor c;
  return c;
}

// Camera at (v t, 0, 1.5) looking along +x: camera z = world x, camera x = -world y, y = -z.
slam::SE3 cameraAt(double t) {
  slam::SE3 T;
  T.R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T.t = Eigen::Vector3d(kSpeed * t, 0.0, 1.5);
  return T;
}

slam::Frame frameAt(const slam::Pinhole& cam, int k) {
  slam::Frame f;
  f.index = k;
  f.t = k / kRate;
  const slam::SE3 T = cameraAt(f.t);
  const auto& pts = corridor().points;
  const double x0 = T.t.x();
  // Points are sorted by x: look at the window ahead only.
  const int first = std::max(0, static_cast<int>((x0 + 0.5 - 1.0) / 0.125) * 2);
  for (int i = first; i < static_cast<int>(pts.size()); ++i) {
    const Eigen::Vector3d p_c = T.R.transpose() * (pts[static_cast<std::size_t>(i)] - T.t);
    if (p_c.z() > 12.0) break;
    if (p_c.z() < 0.5) continue;
    const Eigen::Vector2d uv = slam::project(cam, p_c);
    if (slam::inImage(cam, uv, 5.0)) f.features.push_back({i, uv, 1.0});
  }
  return f;
}

slam::MonoSlamOptions filterOptions() {
  slam::MonoSlamOptions o;
  o.process.sigma_linear_acc = 0.2;
  o.process.sigma_angular_acc = 0.2;
  o.prior.inverse_depth_mean = 0.2;
  o.prior.inverse_depth_sigma = 0.1;
  o.max_new_per_frame = 5;
  return o;
}

slam::MonoSlam::InitialCamera initialCamera() {
  slam::MonoSlam::InitialCamera ic;
  ic.T_wc = cameraAt(0.0);
  ic.v_w = Eigen::Vector3d(kSpeed, 0, 0);
  ic.sigma_velocity = 0.01;
  ic.sigma_angular_velocity = 0.01;
  return ic;
}

struct Row {
  std::string series;
  double size;  // local maps, or features of the full EKF
  double features, frame_us;
};

// Local maps: run until `maps` local maps have been closed, then time frames.
void BM_LocalMapsFrame(benchmark::State& state) {
  const int maps = static_cast<int>(state.range(0));
  const bool joined = state.range(1) == 0;
  slam::Pinhole cam;
  slam::LocalMapsOptions o;
  o.method = joined ? slam::LocalMapsOptions::Method::Joined : slam::LocalMapsOptions::Method::BaseFrames;
  o.max_features = 100;
  o.filter = filterOptions();
  slam::LocalMapsEstimator est(cam, o, initialCamera());
  int k = 1;
  while (est.localMapCount() - 1 < maps && k < 200000) {
    est.advance(k / kRate);
    slam::SensorEvent e;
    e.t = k / kRate;
    e.data = frameAt(cam, k);
    est.process(e);
    ++k;
  }
  if (est.health().diverged) {
    state.SkipWithError(("diverged: " + est.health().reason).c_str());
    return;
  }
  int frames = 0;
  const int closed_at_start = est.localMapCount() - 1;
  const double local0 = est.seconds() - est.globalSeconds();
  double worst_us = 0.0;
  for (auto _ : state) {
    state.PauseTiming();  // the measurement generation is not the filter's
    slam::SensorEvent e;
    e.t = k / kRate;
    e.data = frameAt(cam, k);
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    est.process(e);
    worst_us = std::max(worst_us, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    ++k;
    ++frames;
  }
  state.counters["closed_maps"] = closed_at_start;
  // The local filter's share: the estimator's time less the global level's (closing, joining).
  state.counters["local_us"] = frames ? 1e6 * (est.seconds() - est.globalSeconds() - local0) / frames : 0.0;
  state.counters["closed_at_end"] = est.localMapCount() - 1;
  state.counters["worst_frame_us"] = worst_us;
  state.counters["current_features"] = est.currentFeatures();
  state.counters["global_features"] = est.globalMap().featureCount();
  state.counters["global_dim"] = est.globalMap().dim();
  state.counters["frames_to_set_up"] = k - frames;
  state.SetLabel(joined ? "joined" : "base_frames");
}

// One full EKF: run until it holds `features` features, then time frames.
void BM_FullEkfFrame(benchmark::State& state) {
  const int features = static_cast<int>(state.range(0));
  slam::Pinhole cam;
  slam::MonoSlamOptions o = filterOptions();
  o.max_landmarks = features;
  slam::MonoSlam f(cam, o, initialCamera());
  int k = 1;
  while (f.report().landmarks < features && k < 200000) {
    f.predict(k / kRate);
    f.update(frameAt(cam, k));
    ++k;
  }
  if (f.diverged()) {
    state.SkipWithError(("diverged: " + f.divergence()).c_str());
    return;
  }
  for (auto _ : state) {
    state.PauseTiming();
    const slam::Frame fr = frameAt(cam, k);
    state.ResumeTiming();
    f.predict(k / kRate);
    f.update(fr);
    ++k;
  }
  state.counters["features"] = f.report().landmarks;
  state.counters["state_dim"] = f.state().dim();
  state.SetLabel("full_ekf");
}

class FitReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      // CPU time: the machine is shared, and the wall time of a frame then includes waiting for a
      // core (both are in the table above).
      const double us = r.GetAdjustedCPUTime() / benchmark::GetTimeUnitMultiplier(r.time_unit) * 1e6;
      const std::string label = r.report_label;
      if (label == "full_ekf")
        rows_.push_back({label, r.counters.at("features"), r.counters.at("features"), us});
      else {
        rows_.push_back({label, r.counters.at("closed_maps"), r.counters.at("global_features"), us});
        rows_.push_back({label + "_local", r.counters.at("closed_maps"), r.counters.at("global_features"),
                         r.counters.at("local_us")});
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    double base = 0.0;
    for (const Row& r : rows_)
      if (r.series == "full_ekf" && r.size == 100) base = r.frame_us;
    std::printf("\n%-18s %12s %16s %14s %12s\n", "series", "maps|feats", "total features", "CPU/frame [us]",
                "/ baseline");
    std::map<std::string, std::vector<Row>> by;
    for (const Row& r : rows_) {
      std::printf("%-18s %12.0f %16.0f %14.1f %12.3f\n", r.series.c_str(), r.size, r.features, r.frame_us,
                  base > 0 ? r.frame_us / base : NAN);
      by[r.series].push_back(r);
    }
    std::printf("(baseline: full EKF with 100 features in this run, %.1f us a frame; 30 Hz is 33333 us)\n", base);
    for (const auto& [name, v] : by) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
      for (const Row& r : v) {
        if (!(r.size > 0)) continue;
        const double x = std::log(r.size), y = std::log(r.frame_us);
        sx += x, sy += y, sxx += x * x, sxy += x * y, m += 1;
      }
      if (m >= 2)
        std::printf("%s: growth exponent of frame time in %s (log-log fit over %d sizes): %.3f\n", name.c_str(),
                    name == "full_ekf" ? "the number of features" : "the number of closed local maps",
                    static_cast<int>(m), (m * sxy - sx * sy) / (m * sxx - sx * sx));
    }
  }

 private:
  std::vector<Row> rows_;
};

}  // namespace

BENCHMARK(BM_FullEkfFrame)->Arg(100)->Arg(200)->Arg(500)->Arg(1000)->Iterations(150)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LocalMapsFrame)
    ->Args({1, 0})->Args({5, 0})->Args({20, 0})->Args({50, 0})
    ->Args({1, 1})->Args({5, 1})->Args({20, 1})->Args({50, 1})
    ->Iterations(300)->Unit(benchmark::kMicrosecond);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  FitReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
