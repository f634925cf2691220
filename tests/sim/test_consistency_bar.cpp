// The consistency bar of MonoSLAM in the static room (scenarios/room_static.yaml as
// committed: known target spanning depth, small hand-shake, process noise equal to the RMS of
// the true acceleration): over 50 runs (run indices 0-49, seed 1) the camera pose ANEES lies
// inside its two-sided 95% chi-square band for at least 90% of the first 150 frames, with
// inverse scaling (the default, anchored until linear) and with inverse depth; and the
// converged features' ANEES (3 dof, pooled over the features of a frame) lies inside its
// band for at least 90% of the frames where features are scored. A consistent filter is
// inside about 95% of the time; the bar allows for the correlation of consecutive frames.
// XYZ with an undelayed depth prior is checked to fail the same bar, so the test can fail.
// The figures of docs/results.md come from the same runs (`slambot mc`).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

namespace {

struct BarResult {
  double pose_inside = 0.0;      // fraction of frames 0-149 with pose ANEES in its 95% band
  double pose_anees = 0.0;       // pooled over those frames
  double landmark_inside = 0.0;  // fraction of frames with scored features whose ANEES is in band
  int landmark_frames = 0;
};

BarResult runBar(const std::string& landmark) {
  const sim::LoadResult lr = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_static.yaml",
                                                   {"duration=5", "estimator.landmark=" + landmark});
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  const sim::Scenario& s = *lr.scenario;
  constexpr int kRuns = 50;
  sim::AneesAccumulator pose(6, 0.95);
  std::vector<double> nees_sum;
  std::vector<long long> values;
  for (int run = 0; run < kRuns; ++run) {
    sim::RunOptions o;
    o.run = static_cast<std::uint64_t>(run);
    const sim::RunResult r = sim::runEstimator(s, o);
    REQUIRE_FALSE(r.diverged);
    for (const auto& m : r.frames) {
      pose.add(m.frame, run, m.nees_pose);
      const auto f = static_cast<std::size_t>(m.frame);
      if (nees_sum.size() <= f) nees_sum.resize(f + 1, 0.0), values.resize(f + 1, 0);
      nees_sum[f] += m.landmark_nees_sum;
      values[f] += m.landmarks_scored;
    }
  }
  BarResult b;
  const auto sum = pose.summary(0, 149);
  REQUIRE(sum.frames_scored == 150);
  b.pose_inside = sum.fraction_inside;
  b.pose_anees = sum.anees;
  int inside = 0;
  for (std::size_t f = 0; f < values.size(); ++f) {
    if (values[f] == 0) continue;
    ++b.landmark_frames;
    // sum ~ chi2(3 values): the ANEES band with `values` runs of 3 dof.
    const sim::ChiSquareBand band = sim::aneesBand(3, static_cast<int>(values[f]), 0.95);
    if (band.contains(nees_sum[f] / static_cast<double>(values[f]))) ++inside;
  }
  b.landmark_inside = b.landmark_frames ? static_cast<double>(inside) / b.landmark_frames : 0.0;
  return b;
}

}  // namespace

TEST_CASE("room_static: camera and landmark ANEES inside their bands for 90% of the first 150 frames",
          "[monoslam][statistical][scenario]") {
  for (const char* landmark : {"inverse_scaling", "inverse_depth"}) {
    const BarResult b = runBar(landmark);
    INFO(landmark << ": pose ANEES " << b.pose_anees << ", frames inside " << b.pose_inside
                  << "; landmark frames inside " << b.landmark_inside << " of " << b.landmark_frames);
    CHECK(b.pose_inside >= 0.90);
    CHECK(b.landmark_frames > 100);
    CHECK(b.landmark_inside >= 0.90);
  }
}

TEST_CASE("room_static: XYZ with an undelayed depth prior fails the same bar", "[monoslam][statistical][scenario]") {
  const BarResult b = runBar("xyz");
  INFO("xyz: pose ANEES " << b.pose_anees << ", frames inside " << b.pose_inside << "; landmark frames inside "
                          << b.landmark_inside);
  CHECK(b.pose_inside < 0.5);
  CHECK(b.landmark_inside < 0.5);
}
