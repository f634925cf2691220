// Bearing-only tracking throughput: one tracker's predict + update (the per-feature cost),
// a frame of a bank with 100 trackers, and `slambot observe`'s study of a 300-frame scenario
// (scenarios/handshake.yaml cut to 10 s, truth-only and with 10 runs). Baseline, measured in
// the same run: a 7x7 dense covariance propagation F P F^T, the core of one predict.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <memory>

#include "ratio_reporter.hpp"
#include "sim/observe.hpp"
#include "sim/scenario_loader.hpp"
#include "slam/bot/tracker_bank.hpp"
#include "slam/geometry/so3.hpp"

namespace {

slam::EgoMotion stepMotion(int k) {
  slam::EgoMotion m;
  m.R = slam::so3Exp(Eigen::Vector3d(0.001 * std::sin(0.3 * k), 0.002, -0.001));
  m.T = Eigen::Vector3d(0.002 * std::cos(0.7 * k), -0.001, 0.001);
  m.dt = 1.0 / 30.0;
  return m;
}

void BM_CovariancePropagation7(benchmark::State& state) {
  slam::Mat7 F = slam::Mat7::Identity(), P = slam::Mat7::Identity();
  F(0, 3) = 0.1;
  for (auto _ : state) {
    P = F * P * F.transpose();
    P *= 0.999;
    benchmark::DoNotOptimize(P.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_TrackerPredictUpdate(benchmark::State& state) {
  const slam::Pinhole cam;
  slam::BotOptions o;
  slam::BearingOnlyTracker t(cam, o, Eigen::Vector2d(300.0, 200.0), 1.0, Eigen::Vector3d(0.1, 0.0, 0.0));
  int k = 0;
  for (auto _ : state) {
    t.predict(stepMotion(k));
    Eigen::Vector2d uv;
    slam::botMeasure(cam, t.x(), &uv);
    benchmark::DoNotOptimize(t.update(uv + Eigen::Vector2d(0.3, -0.2), 1.0));
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_BankFrame100(benchmark::State& state) {
  const slam::Pinhole cam;
  slam::TrackerBankOptions o;
  o.max_trackers = 100;
  slam::Frame f;
  for (int i = 0; i < 100; ++i)
    f.features.push_back({i, Eigen::Vector2d(20.0 + 6.0 * i, 60.0 + 3.5 * i), 1.0});
  const slam::Frame f0 = f;
  auto bank = std::make_unique<slam::TrackerBank>(cam, o);
  bank->update(f);
  int k = 1;
  long alive = 0;
  for (auto _ : state) {
    if (k % 60 == 0) {  // a fresh bank every 2 s of frames (the test motion is not a scene)
      state.PauseTiming();
      bank = std::make_unique<slam::TrackerBank>(cam, o);
      f = f0;
      bank->update(f);
      state.ResumeTiming();
    }
    bank->predict(stepMotion(k));
    // Each tracker's measurement near its own prediction (so none is gated or lost); making
    // them is part of the timed frame, 100 botMeasure calls.
    f.index = k;
    for (slam::FeatureMeasurement& m : f.features) {
      const slam::BearingOnlyTracker* t = bank->tracker(m.id);
      if (t) slam::botMeasure(cam, t->x(), &m.uv), m.uv += Eigen::Vector2d(0.1, -0.1);
    }
    bank->update(f);
    alive += bank->report().updated;
    ++k;
  }
  state.SetItemsProcessed(alive);
  state.counters["updated_per_frame"] = static_cast<double>(alive) / static_cast<double>(state.iterations());
}

void BM_Observe300Frames(benchmark::State& state) {
  const sim::LoadResult r =
      sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/handshake.yaml", {"duration=9.97"});
  if (!r.ok()) std::abort();
  sim::ObserveOptions o;
  o.runs = static_cast<int>(state.range(0));
  o.jobs = 1;
  for (auto _ : state) benchmark::DoNotOptimize(sim::observeScenario(*r.scenario, o).frames.size());
  state.counters["frames"] = r.scenario->frameCount();
}

}  // namespace

BENCHMARK(BM_CovariancePropagation7);
BENCHMARK(BM_TrackerPredictUpdate);
BENCHMARK(BM_BankFrame100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Observe300Frames)->Arg(0)->Arg(10)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_CovariancePropagation7"); }
