// Gating against 1-point RANSAC on the static room (scenarios/room_static.yaml, projection
// sensor) with a share of the measurements replaced by uniform pixels (sensor.outlier_rate):
// camera pose ANEES and the fraction of frames inside its 95% band, position and orientation
// RMSE, and, scored with the sensor's truth flag, the outliers the filter fused and the
// inliers it left out. The [slow] test is the bar of issue 18 at 20% outliers; the hidden
// table test prints docs/results.md's table ("1-point RANSAC against gating").
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "sim/estimator_factory.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"
#include "sim/simulated_run.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/monoslambot/monoslambot_estimator.hpp"

namespace {

struct OutlierFigures {
  double pose_inside = 0.0;  // fraction of the frames with pose ANEES inside its 95% band
  double pose_anees = 0.0;   // pooled over the frames and runs
  double rmse_position = 0.0, rmse_orientation = 0.0;  // [m], [rad], over every frame and run
  long outliers = 0, outliers_fused = 0;  // outlier measurements of map features, and fused ones
  long inliers = 0, inliers_rejected = 0;
  double hypotheses = 0.0;  // per frame, mean
  int diverged = 0;
};

OutlierFigures runOutliers(double rate, const std::string& update, int seed, int runs, double duration) {
  const sim::LoadResult lr = sim::loadScenarioFile(
      SLAMBOT_SOURCE_DIR "/scenarios/room_static.yaml",
      {"duration=" + std::to_string(duration), "seed=" + std::to_string(seed),
       "sensor.outlier_rate=" + std::to_string(rate), "estimator.update=" + update});
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  const sim::Scenario& s = *lr.scenario;
  sim::AneesAccumulator pose(6, 0.95);
  OutlierFigures f;
  double se_p = 0.0, se_r = 0.0;
  long scored = 0, frames = 0, hyp = 0;
  int last_frame = 0;
  for (int run = 0; run < runs; ++run) {
    sim::SimulatedRun src(s, static_cast<std::uint64_t>(run));
    const std::vector<slam::SensorEvent>* events = &src.next();
    sim::EstimatorSetup setup = sim::makeEstimator(s, src, static_cast<std::uint64_t>(run));
    auto* est = dynamic_cast<slam::MonoSlamBotEstimator*>(setup.estimator.get());
    REQUIRE(est);
    bool diverged = false;
    while (true) {
      const int index = src.frameIndex();
      last_frame = index;
      if (!diverged) {
        for (const slam::SensorEvent& e : *events) est->process(e);
        diverged = est->health().diverged;
        if (diverged) ++f.diverged;
      }
      if (!diverged) {
        const slam::FrameReport& rep = est->filter().slam().report();
        const sim::SimFrame& fr = src.frame();
        std::set<int> outlier_ids;
        for (std::size_t i = 0; i < fr.truth.measurements.size(); ++i)
          if (fr.truth.measurements[i].outlier) outlier_ids.insert(fr.truth.measurements[i].id);
        for (int id : rep.fused) (outlier_ids.count(id) ? (++f.outliers, ++f.outliers_fused) : ++f.inliers);
        for (int id : rep.rejected) (outlier_ids.count(id) ? ++f.outliers : (++f.inliers, ++f.inliers_rejected));
        hyp += rep.hypotheses;
        ++frames;
        const slam::CameraEstimate c = *est->camera();
        const slam::SE3& T = src.camera().T_wc;
        pose.add(index, run, sim::poseNees(T, c.T_wc, c.P_pose).pose);
        se_p += (T.t - c.T_wc.t).squaredNorm();
        se_r += slam::so3Log(c.T_wc.R.transpose() * T.R).squaredNorm();
        ++scored;
      } else {
        pose.add(index, run, NAN);
      }
      if (src.done()) break;
      events = &src.next();
    }
  }
  const auto sum = pose.summary(0, last_frame);
  f.pose_inside = sum.fraction_inside;
  f.pose_anees = sum.anees;
  f.rmse_position = std::sqrt(se_p / static_cast<double>(std::max(scored, 1L)));
  f.rmse_orientation = std::sqrt(se_r / static_cast<double>(std::max(scored, 1L)));
  f.hypotheses = static_cast<double>(hyp) / static_cast<double>(std::max(frames, 1L));
  return f;
}

std::string describe(const OutlierFigures& f) {
  char b[400];
  std::snprintf(b, sizeof b,
                "inside %.3f, ANEES %.2f, RMSE %.2f mm / %.3f deg, outliers fused %ld of %ld (%.4f), inliers "
                "rejected %ld of %ld (%.4f), hypotheses/frame %.1f, diverged %d",
                f.pose_inside, f.pose_anees, 1e3 * f.rmse_position, f.rmse_orientation * 180.0 / M_PI,
                f.outliers_fused, f.outliers, f.outliers ? double(f.outliers_fused) / double(f.outliers) : 0.0,
                f.inliers_rejected, f.inliers, f.inliers ? double(f.inliers_rejected) / double(f.inliers) : 0.0,
                f.hypotheses, f.diverged);
  return b;
}

}  // namespace

TEST_CASE("room_static at 20% outliers: 1-point RANSAC keeps the pose ANEES in band, gating alone does not",
          "[monoslam][statistical][scenario][slow]") {
  // Issue 18's bar. 10 runs (indices 0-9) at each of the scenario seeds 1 and 2, 10 s each
  // (300 frames), sensor.outlier_rate 0.2. RANSAC: pose ANEES inside its 95% band (10 runs) for
  // at least 80% of the frames at each seed; gating: below 50% at each seed, and it fuses more
  // outliers than RANSAC.
  for (int seed : {1, 2}) {
    const OutlierFigures g = runOutliers(0.2, "gating", seed, 10, 10.0);
    const OutlierFigures r = runOutliers(0.2, "one_point_ransac", seed, 10, 10.0);
    INFO("seed " << seed << "\n  gating: " << describe(g) << "\n  ransac: " << describe(r));
    CHECK(r.diverged == 0);
    CHECK(r.pose_inside >= 0.80);
    CHECK(g.pose_inside < 0.50);
    CHECK(r.outliers_fused < g.outliers_fused);
  }
}

TEST_CASE("room_static outlier table: gating and 1-point RANSAC at 0, 10, 20, 30% outliers", "[.][ransac_table]") {
  // Prints the table of docs/results.md; checks only that every run was scored.
  for (double rate : {0.0, 0.1, 0.2, 0.3})
    for (int seed : {1, 2})
      for (const char* update : {"gating", "one_point_ransac"}) {
        const OutlierFigures f = runOutliers(rate, update, seed, 10, 20.0);
        std::printf("rate %.1f seed %d %-17s %s\n", rate, seed, update, describe(f).c_str());
        std::fflush(stdout);
        CHECK(f.inliers > 0);
      }
}
