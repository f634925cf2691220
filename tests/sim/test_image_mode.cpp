// The image mode (`sensor: image`): the scenario keys and their errors, and short runs of
// room_static and room_walkers from rendered frames: headless, deterministic, front-end ids
// associated by the estimator, the truth of each track (fixed at its detection from the depth
// and id buffers, moving with its object) agreeing with the measurements, the filter
// tracking the camera. Longer figures: docs/results.md, "Image mode".
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/estimator_factory.hpp"
#include "sim/simulated_run.hpp"
#include "sim/image_sensor.hpp"
#include "sim/scenario_loader.hpp"

namespace {

sim::Scenario load(const std::string& file, const std::vector<std::string>& overrides) {
  const sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.scenario);
  return *lr.scenario;
}

std::vector<std::string> errorsOf(const std::vector<std::string>& overrides) {
  const sim::LoadResult lr =
      sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml", overrides);
  std::vector<std::string> out;
  for (const auto& e : lr.errors) out.push_back(sim::formatDiagnostic(e));
  return out;
}

bool anyContains(const std::vector<std::string>& v, const std::string& a, const std::string& b) {
  return std::any_of(v.begin(), v.end(),
                     [&](const std::string& s) { return s.find(a) != std::string::npos && s.find(b) != std::string::npos; });
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST_CASE("image-mode scenario keys are read and checked", "[image][unit]") {
  const sim::Scenario s = load("room_static.yaml", {"sensor.type=image", "sensor.pixel_sigma_px=0.6",
                                                    "sensor.search_radius_px=15",
                                                    "sensor.frontend={method: klt, max_features: 80, patch_size: 9}"});
  CHECK(s.sensor.type == sim::SensorConfig::Type::Image);
  CHECK(s.sensor.frontend.method == slam::SearchMethod::kKlt);
  CHECK(s.sensor.frontend.max_features == 80);
  CHECK(s.sensor.frontend.patch_size == 9);
  CHECK(s.sensor.pixel_sigma == 0.6);
  // One pixel-noise field: the factory gives the front end the sensor's sd (what its
  // measurements claim, and what the map's search regions are predicted for).
  sim::SimulatedRun source(s, 0);
  source.next();
  const sim::EstimatorSetup setup = sim::makeEstimator(s, source, 0);
  REQUIRE(setup.image_stage != nullptr);
  CHECK(setup.image_stage->frontEnd().options().pixel_sigma_px == 0.6);
  CHECK(setup.image_stage->frontEnd().options().default_search_radius_px == 15.0);
  CHECK(s.sensor.search_radius == 15.0);

  CHECK(anyContains(errorsOf({"sensor.frontend={max_features: 50}"}), "sensor.frontend", "for sensor type 'image' only"));
  CHECK(anyContains(errorsOf({"sensor.type=image", "sensor.frontend={patch_size: 10}"}), "patch_size", "must be odd"));
  CHECK(anyContains(errorsOf({"sensor.type=image", "sensor.frontend={metod: klt}"}), "metod", "method"));
  CHECK(anyContains(errorsOf({"sensor.type=image", "estimator.type=bot", "estimator.trackers={}"}), "sensor.type",
                    "needs an estimator with SLAM"));
  CHECK(anyContains(errorsOf({"sensor.type=pixels"}), "sensor.type", "image"));
}

TEST_CASE("room_static from images: ids, truth, determinism, camera tracked", "[image][scenario]") {
  // 2 s (61 frames) of room_static from rendered frames, sigma 0.6 px, seed 1, run 0.
  const sim::Scenario s = load("room_static.yaml", {"duration=2", "sensor.type=image", "sensor.pixel_sigma_px=0.6"});
  const sim::RunResult a = sim::runEstimator(s, sim::RunOptions{});
  REQUIRE(a.image);
  REQUIRE_FALSE(a.diverged);
  REQUIRE(a.frames.size() == 61);
  // Every front-end measurement has an image id; the known target keeps its own.
  int target_measured = 0;
  for (const auto& m : a.frames) target_measured += m.measured > 0 ? 1 : 0;
  CHECK(target_measured == 61);
  REQUIRE(a.image_measurements.size() > 2000);
  std::vector<double> detection_err, tracked_err;
  long mismatches = 0, tracked = 0;
  for (const sim::ImageMeasurementRecord& m : a.image_measurements) {
    REQUIRE(m.truth.id >= sim::kImageFeatureIdBase);
    CHECK(m.truth.object == -1);  // nothing moves in this room
    if (!m.truth.known) continue;
    if (m.truth.detection) {
      detection_err.push_back(m.truth.error_px);
    } else {
      ++tracked;
      mismatches += m.truth.mismatch ? 1 : 0;
      if (!m.truth.mismatch) tracked_err.push_back(m.truth.error_px);
    }
  }
  // At its detection a track's point is the surface point under the pixel: it projects back
  // onto the pixel (up to the depth buffer's resolution).
  INFO("detection error median " << median(detection_err) << " px");
  CHECK(median(detection_err) < 0.01);
  // Tracked: measured 2 s figures are median 0.14 px, mismatches 1.2 %.
  INFO("tracked error median " << median(tracked_err) << " px, mismatches " << mismatches << " of " << tracked);
  CHECK(median(tracked_err) < 0.3);
  CHECK(mismatches < 0.03 * tracked);
  // The map is built from the front end's features and the camera stays within a few cm.
  CHECK(a.final_landmarks.size() >= 20);  // 10 known target points and one new feature a frame while few match
  for (const auto& l : a.final_landmarks) CHECK((l.known || l.id >= sim::kImageFeatureIdBase));
  CHECK(a.frames.back().error_position < 0.03);
  // timing.json's three clocks are all running: the filter behind the image stage keeps its
  // own (it read 0 when the stage's unused clock was reported), the front end and the renderer theirs.
  CHECK(a.seconds > 0.0);
  CHECK(a.frontend_seconds > 0.0);
  CHECK(a.render_seconds > 0.0);
  // Same scenario, seed and binary: the same numbers.
  const sim::RunResult b = sim::runEstimator(s, sim::RunOptions{});
  REQUIRE(b.image_measurements.size() == a.image_measurements.size());
  for (std::size_t i = 0; i < a.image_measurements.size(); ++i) {
    REQUIRE(a.image_measurements[i].truth.id == b.image_measurements[i].truth.id);
    REQUIRE(a.image_measurements[i].truth.uv == b.image_measurements[i].truth.uv);
  }
  for (std::size_t i = 0; i < a.frames.size(); ++i) REQUIRE(a.frames[i].nees_pose == b.frames[i].nees_pose);
  CHECK(sim::runSummary(s, a).dump() == sim::runSummary(s, b).dump());
}

TEST_CASE("room_walkers from images: tracks on walkers move with them", "[image][scenario]") {
  // 4 s of room_walkers, oracle labels, seed 7: tracks detected on a walker keep their point in
  // the walker's frame, so their truth moves with it: the matched tracked measurements stay
  // within a pixel of it, and the truth speed of those features is the walker's.
  const sim::Scenario s = load("room_walkers.yaml", {"duration=4", "sensor.type=image", "estimator.type=oracle"});
  const sim::RunResult r = sim::runEstimator(s, sim::RunOptions{});
  REQUIRE_FALSE(r.diverged);
  std::vector<double> err;
  int detections_on_objects = 0;
  for (const sim::ImageMeasurementRecord& m : r.image_measurements) {
    if (m.truth.object < 0 || !m.truth.known) continue;
    if (m.truth.detection) {
      ++detections_on_objects;
      continue;
    }
    if (!m.truth.mismatch) err.push_back(m.truth.error_px);
  }
  INFO("tracks on walkers " << detections_on_objects << ", matched measurements " << err.size());
  REQUIRE(detections_on_objects >= 3);
  REQUIRE(err.size() >= 30);
  CHECK(median(err) < 1.0);
  // Their trackers are scored against that truth.
  int scored = 0;
  for (const auto& m : r.frames) scored += m.trackers_scored;
  CHECK(scored > 0);
}
