// Gating against 1-point RANSAC on the static room (scenarios/room_static.yaml, projection
// sensor) with a share of the measurements replaced by uniform pixels (sensor.outlier_rate):
// camera pose ANEES and the fraction of frames inside its 95% band, position and orientation
// RMSE, and, scored with the sensor's truth flag, the outliers the filter fused and the
// inliers it left out. The [slow] test is the bar of issue 18 at 20% outliers; the hidden
// tests print docs/results.md's table ("1-point RANSAC against gating") and its diagnostic.
#include <algorithm>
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
  long outliers_fused_far = 0;  // fused outliers more than 3 px from the true projection
  long inits = 0, inits_from_outliers = 0;  // new map features, and those started from an outlier's pixel
  double hypotheses = 0.0;  // per frame, mean
  int diverged = 0;
};

// clean_init (a diagnostic that uses the truth): outlier measurements of features not in the
// map are removed before the filter sees the frame, so that no feature starts from an
// outlier's pixel while the map's own measurements keep theirs.
OutlierFigures runOutliers(double rate, double radius, const std::string& update, int seed, int runs, double duration,
                           bool clean_init = false) {
  const sim::LoadResult lr = sim::loadScenarioFile(
      SLAMBOT_SOURCE_DIR "/scenarios/room_static.yaml",
      {"duration=" + std::to_string(duration), "seed=" + std::to_string(seed),
       "sensor.outlier_rate=" + std::to_string(rate), "sensor.outlier_radius_px=" + std::to_string(radius),
       "estimator.update=" + update});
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
        for (const slam::SensorEvent& e : *events) {
          const auto* frame = std::get_if<slam::Frame>(&e.data);
          if (!clean_init || !frame) {
            est->process(e);
            continue;
          }
          slam::SensorEvent clean = e;
          auto& fs = std::get<slam::Frame>(clean.data).features;
          const sim::SimFrame& fr = src.frame();
          std::set<int> drop;
          for (std::size_t i = 0; i < fr.truth.measurements.size(); ++i)
            if (fr.truth.measurements[i].outlier && !est->filter().slam().hasFeature(fr.truth.measurements[i].id))
              drop.insert(fr.truth.measurements[i].id);
          fs.erase(std::remove_if(fs.begin(), fs.end(), [&](const slam::FeatureMeasurement& m) { return drop.count(m.id) > 0; }),
                   fs.end());
          est->process(clean);
        }
        diverged = est->health().diverged;
        if (diverged) ++f.diverged;
      }
      if (!diverged) {
        const slam::FrameReport& rep = est->filter().slam().report();
        const sim::SimFrame& fr = src.frame();
        std::set<int> outlier_ids, far_ids;
        for (std::size_t i = 0; i < fr.truth.measurements.size(); ++i) {
          const render::MeasurementTruth& mt = fr.truth.measurements[i];
          if (!mt.outlier) continue;
          outlier_ids.insert(mt.id);
          if ((fr.measurements.features[i].uv - mt.uv_true).norm() > 3.0) far_ids.insert(mt.id);
        }
        for (int id : rep.fused) {
          (outlier_ids.count(id) ? (++f.outliers, ++f.outliers_fused) : ++f.inliers);
          f.outliers_fused_far += far_ids.count(id) ? 1 : 0;
        }
        for (const slam::LandmarkEstimate& l : est->filter().slam().landmarks())
          if (!l.known && l.first_frame == index) ++f.inits, f.inits_from_outliers += outlier_ids.count(l.id) ? 1 : 0;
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
  char b[600];
  std::snprintf(b, sizeof b,
                "inside %.3f, ANEES %.2f, RMSE %.2f mm / %.3f deg, outliers fused %ld of %ld (%.4f), inliers "
                "rejected %ld of %ld (%.4f), fused outliers > 3 px off %ld, new features %ld (from outliers %ld), "
                "hypotheses/frame %.1f, diverged %d",
                f.pose_inside, f.pose_anees, 1e3 * f.rmse_position, f.rmse_orientation * 180.0 / M_PI,
                f.outliers_fused, f.outliers, f.outliers ? double(f.outliers_fused) / double(f.outliers) : 0.0,
                f.inliers_rejected, f.inliers, f.inliers ? double(f.inliers_rejected) / double(f.inliers) : 0.0,
                f.outliers_fused_far, f.inits, f.inits_from_outliers, f.hypotheses, f.diverged);
  return b;
}

}  // namespace

TEST_CASE("room_static at 20% outliers: 1-point RANSAC against gating", "[monoslam][statistical][scenario][slow]") {
  // Issue 18's bar, 10 runs (indices 0-9) of 20 s (601 frames) at each of the scenario seeds 1
  // and 2, sensor.outlier_rate 0.2. Figures measured (docs/results.md, "1-point RANSAC against
  // gating"):
  // - Outliers uniform over the image (radius 0): the gate of a converged map is a few pixels
  //   wide, so gating alone rejects nearly all (fuses 10 and 8 of 30000) and both are in band:
  //   gating 0.945 / 0.967, RANSAC 0.958 / 0.950. Bound: both >= 0.90.
  // - Outliers within 10 px of the true projection (active search's mismatches): gating fuses
  //   18% of them and is in band for 0.817 / 0.551 of the frames; RANSAC fuses 11% (a quarter
  //   of those more than 3 px off) and is in band for 0.945 / 0.779. Bounds: RANSAC at least
  //   0.10 above gating and >= 0.75, fewer than 0.7 x gating's outliers fused.
  // - The rest of RANSAC's shortfall at seed 2 is features started from an outlier's pixel
  //   (200 of 887): with those outliers kept out of initialisation (a diagnostic through the
  //   truth) RANSAC is in band for 0.948 / 0.902 and gating 0.842 / 0.809. Bound: RANSAC >=
  //   0.90, gating < 0.85.
  for (int seed : {1, 2}) {
    const OutlierFigures gu = runOutliers(0.2, 0.0, "gating", seed, 10, 20.0);
    const OutlierFigures ru = runOutliers(0.2, 0.0, "one_point_ransac", seed, 10, 20.0);
    const OutlierFigures g = runOutliers(0.2, 10.0, "gating", seed, 10, 20.0);
    const OutlierFigures r = runOutliers(0.2, 10.0, "one_point_ransac", seed, 10, 20.0);
    const OutlierFigures gc = runOutliers(0.2, 10.0, "gating", seed, 10, 20.0, true);
    const OutlierFigures rc = runOutliers(0.2, 10.0, "one_point_ransac", seed, 10, 20.0, true);
    INFO("seed " << seed << "\n  uniform, gating: " << describe(gu) << "\n  uniform, ransac: " << describe(ru)
                 << "\n  10 px, gating: " << describe(g) << "\n  10 px, ransac: " << describe(r)
                 << "\n  10 px clean init, gating: " << describe(gc) << "\n  10 px clean init, ransac: " << describe(rc));
    CHECK(gu.diverged + ru.diverged + g.diverged + r.diverged + gc.diverged + rc.diverged == 0);
    CHECK(gu.pose_inside >= 0.90);
    CHECK(ru.pose_inside >= 0.90);
    CHECK(r.pose_inside >= g.pose_inside + 0.10);
    CHECK(r.pose_inside >= 0.75);
    CHECK(static_cast<double>(r.outliers_fused) < 0.7 * static_cast<double>(g.outliers_fused));
    CHECK(rc.pose_inside >= 0.90);
    CHECK(gc.pose_inside < 0.85);
  }
}

TEST_CASE("room_static outliers: the share of new features started from outliers", "[.][ransac_diagnostic]") {
  // Prints radius 10, rate 0.2, seeds 1 and 2 with outliers kept out of initialisation.
  for (int seed : {1, 2})
    for (const char* update : {"gating", "one_point_ransac"}) {
      const OutlierFigures f = runOutliers(0.2, 10.0, update, seed, 10, 20.0, true);
      std::printf("clean init: radius 10 rate 0.2 seed %d %-17s %s\n", seed, update, describe(f).c_str());
      std::fflush(stdout);
      CHECK(f.inits_from_outliers == 0);
    }
}

TEST_CASE("room_static outlier table: gating and 1-point RANSAC at 0, 10, 20, 30% outliers", "[.][ransac_table]") {
  // Prints the table of docs/results.md; checks only that every run was scored.
  for (double radius : {0.0, 10.0})
  for (double rate : {0.0, 0.1, 0.2, 0.3})
    for (int seed : {1, 2})
      for (const char* update : {"gating", "one_point_ransac"}) {
        if (rate == 0.0 && radius > 0.0) continue;
        const OutlierFigures f = runOutliers(rate, radius, update, seed, 10, 20.0);
        std::printf("radius %.0f rate %.1f seed %d %-17s %s\n", radius, rate, seed, update, describe(f).c_str());
        std::fflush(stdout);
        CHECK(f.inliers > 0);
      }
}
