// The moving-object mask in image-mode runs (sensor.moving_cue, sensor.moving_mask;
// docs/detection.md, section 6): the keys and their errors, a mask that is only scored leaves
// the estimate as it was, a gating mask withholds tracks and is deterministic, and the truth
// hooks of the truth-driven settings are named. Figures: docs/results.md.
#include <catch2/catch.hpp>
#include <algorithm>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"

namespace {

sim::LoadResult loadWalkers(const std::vector<std::string>& overrides) {
  return sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml", overrides);
}

sim::Scenario load(const std::vector<std::string>& overrides) {
  const sim::LoadResult lr = loadWalkers(overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.scenario);
  return *lr.scenario;
}

bool refused(const std::vector<std::string>& overrides, const std::string& where, const std::string& what) {
  const sim::LoadResult lr = loadWalkers(overrides);
  for (const auto& e : lr.errors) {
    const std::string s = sim::formatDiagnostic(e);
    if (s.find(where) != std::string::npos && s.find(what) != std::string::npos) return true;
    UNSCOPED_INFO(s);
  }
  return false;
}

bool hasHook(const sim::RunResult& r, const std::string& h) {
  return std::find(r.truth_hooks.begin(), r.truth_hooks.end(), h) != r.truth_hooks.end();
}

}  // namespace

TEST_CASE("moving-mask keys are read and checked", "[image][unit][detection]") {
  const sim::Scenario s = load({"sensor.type=image", "sensor.moving_cue=mask",
                                "sensor.moving_mask={labelling: graphcut, compensation: depth, pose: true_camera, "
                                "new_reference_deg: 3, new_reference_m: 0.1, dilate_px: 4, frames: 2, blur_px: 0}"});
  CHECK(s.sensor.moving_cue == sim::SensorConfig::MovingCue::Mask);
  CHECK(s.sensor.movingMaskOn());
  CHECK(s.sensor.moving_mask.labelling == slam::detection::Labelling::kGraphCut);
  CHECK(s.sensor.moving_mask.compensation == slam::detection::Compensation::kDepth);
  CHECK(s.sensor.mask_true_camera);
  CHECK(s.sensor.moving_mask.new_reference_deg == 3.0);
  CHECK(s.sensor.moving_mask.dilate_px == 4);
  CHECK(s.sensor.mask_frames == 2);
  CHECK(s.sensor.moving_mask.blur_px == 0);
  // Off by default: the scenario as committed computes no mask.
  CHECK_FALSE(load({"sensor.type=image"}).sensor.movingMaskOn());

  CHECK(refused({"sensor.moving_cue=mask"}, "sensor.moving_cue", "is for sensor type 'image' only"));
  CHECK(refused({"sensor.type=image", "sensor.moving_cue=mask", "estimator.type=monoslambot"}, "sensor.moving_cue",
                "needs estimator.type 'monoslam'"));
  CHECK(refused({"sensor.type=image", "sensor.moving_cue=both"}, "sensor.moving_cue", "needs estimator.type 'monoslambot'"));
  CHECK(refused({"sensor.type=image", "sensor.moving_cue=masks"}, "sensor.moving_cue", "did you mean 'mask'"));
  CHECK(refused({"sensor.type=image", "sensor.moving_mask={compensation: plane}"}, "sensor.moving_mask.compensation",
                "expected one of"));
  CHECK(refused({"sensor.type=image", "sensor.moving_mask={frames: 0}"}, "sensor.moving_mask.frames", "must be in [1, 10000]"));
}

TEST_CASE("a scored-only mask leaves the estimate unchanged, a gating one withholds tracks deterministically",
          "[image][scenario][detection]") {
  // 1.5 s of room_walkers from images (frames 0-45), seed 7, run 0.
  const std::vector<std::string> base = {"duration=1.5", "sensor.type=image", "sensor.moving_mask={score_from_frame: 10}"};
  const sim::RunResult plain = sim::runEstimator(load({"duration=1.5", "sensor.type=image"}), sim::RunOptions{});
  const sim::RunResult scored = sim::runEstimator(load(base), sim::RunOptions{});
  REQUIRE_FALSE(plain.mask);
  REQUIRE(scored.mask);
  REQUIRE(plain.estimate.size() == scored.estimate.size());
  for (std::size_t k = 0; k < plain.estimate.size(); ++k) {
    INFO("frame " << k);
    CHECK(plain.estimate[k].T_wc.t == scored.estimate[k].T_wc.t);
    CHECK(plain.estimate[k].T_wc.R == scored.estimate[k].T_wc.R);
  }
  CHECK(scored.mask->held_mapped == 0);
  CHECK(scored.mask->withheld_new == 0);
  CHECK(scored.mask->frames_scored == 36);  // frames 10-45
  CHECK(scored.mask->new_references >= 1);
  CHECK(scored.mask->pixel_tp > 0);  // walkers are in view and partly found

  std::vector<std::string> gating = base;
  gating.push_back("sensor.moving_cue=mask");
  const sim::RunResult a = sim::runEstimator(load(gating), sim::RunOptions{});
  const sim::RunResult b = sim::runEstimator(load(gating), sim::RunOptions{});
  REQUIRE(a.mask);
  CHECK(a.mask->withheld_new > 0);
  CHECK(a.mask->pixel_tp == b.mask->pixel_tp);
  CHECK(a.mask->pixel_fp == b.mask->pixel_fp);
  CHECK(a.mask->withheld_new == b.mask->withheld_new);
  REQUIRE(a.estimate.size() == b.estimate.size());
  CHECK(a.estimate.back().T_wc.t == b.estimate.back().T_wc.t);
  CHECK_FALSE(hasHook(a, "mask_true_camera"));
  CHECK_FALSE(hasHook(a, "mask_rendered_depth"));
}

TEST_CASE("the truth-driven mask settings are named truth hooks", "[image][scenario][detection]") {
  const sim::RunResult r = sim::runEstimator(
      load({"duration=0.2", "sensor.type=image", "sensor.moving_mask={compensation: depth, pose: true_camera}"}),
      sim::RunOptions{});
  CHECK(hasHook(r, "mask_true_camera"));
  CHECK(hasHook(r, "mask_rendered_depth"));
}
