// The consistency bar of MonoSLAM on the process-model-matched truth
// (scenarios/room_static_pm.yaml as committed: the static room, the camera's motion drawn
// from the filter's own constant-velocity model with the filter's process noise equal to the
// truth's): at 20 runs (run indices 0-19) of each of seeds 1 and 2, the camera pose ANEES lies
// inside its two-sided 95% chi-square band (20 runs: [4.579, 7.611]) for at least 93% of the
// 301 frames. With the model matched, what is left to fail it is the EKF's linearisation and
// the landmark parametrization. The 12 batches of docs/consistency.md sec. 6 (20, 50 and 100
// runs at seeds 1-4) come from `slambot mc` on the same scenario.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

TEST_CASE("room_static_pm: pose ANEES inside its 95% band for >= 93% of frames at 20 runs, seeds 1 and 2",
          "[monoslam][statistical][scenario][slow]") {
  constexpr int kRuns = 20;
  for (const int seed : {1, 2}) {
    const sim::LoadResult lr = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_static_pm.yaml",
                                                     {"seed=" + std::to_string(seed)});
    for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
    const sim::Scenario& s = *lr.scenario;
    sim::AneesAccumulator pose(6, 0.95);
    for (int run = 0; run < kRuns; ++run) {
      sim::RunOptions o;
      o.run = static_cast<std::uint64_t>(run);
      const sim::RunResult r = sim::runEstimator(s, o);
      REQUIRE_FALSE(r.diverged);
      for (const auto& m : r.frames) pose.add(m.frame, run, m.nees_pose);
    }
    const auto sum = pose.summary();
    INFO("seed " << seed << ": pose ANEES " << sum.anees << ", frames inside " << sum.fraction_inside << " of "
                 << sum.frames_scored);
    CHECK(sum.frames_scored == s.frameCount());
    CHECK(sum.fraction_inside >= 0.93);
  }
}
