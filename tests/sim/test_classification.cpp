// Scenario tests of the moving-feature classification (MonoSLAMBOT): the false-alarm rate on a
// static scene against alpha (known camera; SLAM camera with correlated rays; the same rays
// treated as independent), recall and precision in the walkers scene and what they do to the
// camera ANEES, the blind spot, and an object that starts to move. Figures in
// docs/results.md; every size and seed is stated.
#include <catch2/catch.hpp>
#include <array>
#include <map>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

namespace {

sim::Scenario load(const std::string& file, const std::vector<std::string>& overrides) {
  const sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.scenario);
  return *lr.scenario;
}

struct Batch {
  sim::ClassificationCounts first, final_;
  sim::AneesAccumulator pose{6, 0.95};
  std::vector<sim::RunResult> results;
};

Batch runBatch(const sim::Scenario& s, int runs, bool keep = false) {
  Batch b;
  for (int run = 0; run < runs; ++run) {
    sim::RunOptions ro;
    ro.run = static_cast<std::uint64_t>(run);
    sim::RunResult r = sim::runEstimator(s, ro);
    REQUIRE_FALSE(r.diverged);
    b.first.add(sim::countClassifications(r.classification, sim::ClassificationView::First));
    b.final_.add(sim::countClassifications(r.classification, sim::ClassificationView::Final));
    for (const auto& m : r.frames) b.pose.add(m.frame, run, m.nees_pose);
    if (keep) b.results.push_back(std::move(r));
  }
  return b;
}

long long alarms(const sim::ClassificationCounts& c) { return c.n[0][1]; }
long long staticDecided(const sim::ClassificationCounts& c) { return c.n[0][0] + c.n[0][1]; }

}  // namespace

TEST_CASE("static room: the classifier's false-alarm rate is alpha", "[classify][scenario][statistical]") {
  // scenarios/room_static.yaml cut to 10 s, 10 runs (seed 1), alpha 0.05, first
  // classifications of every feature. Test size 0.001: alpha must lie in the exact 99.9%
  // interval of the alarm rate. Measured with 40 runs of 20 s: known camera 0.0527 (288 of
  // 5464), SLAM camera with correlated rays 0.0592 (318 of 5373), the same rays treated as
  // independent 0.0324 (177 of 5467, conservative).
  const std::vector<std::string> base = {"duration=10", "estimator.type=monoslambot", "estimator.classifier={alpha: 0.05}"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> o = base;
    o.insert(o.end(), extra.begin(), extra.end());
    return load("room_static.yaml", o);
  };
  const Batch known = runBatch(with({"estimator.trackers={ego_motion: known_camera}"}), 10);
  const Batch correlated = runBatch(with({}), 10);
  const Batch independent = runBatch(with({"estimator.classifier={alpha: 0.05, correlated: false}"}), 10);
  for (const auto* b : {&known, &correlated, &independent}) {
    const auto ci = sim::binomialInterval(alarms(b->first), staticDecided(b->first), 0.999);
    INFO("alarms " << alarms(b->first) << " of " << staticDecided(b->first) << ", 99.9% interval [" << ci.first << ", "
                   << ci.second << "], undecided " << b->first.n[0][2]);
    CHECK(staticDecided(b->first) > 500);
    CHECK(b->first.n[1][0] + b->first.n[1][1] + b->first.n[1][2] == 0);  // nothing moves
    if (b != &independent) {
      CHECK(ci.first <= 0.05);
      CHECK(ci.second >= 0.05);
    }
  }
  // Treating the SLAM poses' errors as independent overstates the relative uncertainty of
  // the rays: fewer alarms than alpha.
  const double rate_ind = double(alarms(independent.first)) / double(staticDecided(independent.first));
  const double rate_cor = double(alarms(correlated.first)) / double(staticDecided(correlated.first));
  CHECK(rate_ind < 0.05);
  CHECK(rate_ind < rate_cor);
}

TEST_CASE("walkers: MonoSLAMBOT finds the moving features and keeps the camera estimate near its band",
          "[classify][scenario][statistical]") {
  // scenarios/room_walkers.yaml (its classifier settings) cut to 10 s, 10 runs (seed 7):
  // recall and precision of `moving` over each feature's last classification at least 0.95,
  // and the camera ANEES inside its 95% band in most frames, where plain MonoSLAM on the same
  // runs leaves it (tests/sim/test_estimation_run.cpp: under 0.2 of the frames).
  const Batch b = runBatch(load("room_walkers.yaml", {"duration=10", "estimator.type=monoslambot"}), 10);
  const nlohmann::json j = sim::classificationJson(b.final_, 0.001);
  const auto sum = b.pose.summary();
  INFO(j.dump() << "\npose ANEES " << sum.anees << ", frames inside " << sum.fraction_inside);
  CHECK(j["recall"].get<double>() >= 0.95);
  CHECK(j["precision"].get<double>() >= 0.95);
  CHECK(sum.fraction_inside >= 0.8);
}

TEST_CASE("blind spot: a companion walking alongside the camera looks static to the ray bundle",
          "[classify][scenario]") {
  // scenarios/blind_spot.yaml, run 0: the companion (object 0) moves at half the camera's
  // speed beside it, so its rays all pass through one point; the crosser (object 1) does not.
  // Measured: companion 16 of 16 static with either test; crosser 20 of 20 moving with the
  // ray bundle, 19 of 20 with the epipolar test.
  for (const char* method : {"ray_bundle", "epipolar"}) {
    const sim::Scenario s = load("blind_spot.yaml", {std::string("estimator.classifier={alpha: 0.01, min_parallax_deg: 2.0, "
                                                                 "max_frames: 200, method: ") + method + "}"});
    const Batch b = runBatch(s, 1, true);
    std::map<int, std::array<int, 3>> by_object;  // static, moving, undecided
    for (const sim::ClassifiedFeature& f : b.results[0].classification) {
      if (f.rec.attempt != 0 || f.object < 0) continue;
      const int d = f.rec.decision == slam::MotionClass::Static ? 0 : f.rec.decision == slam::MotionClass::Moving ? 1 : 2;
      ++by_object[f.object][static_cast<std::size_t>(d)];
    }
    INFO(method << ": companion " << by_object[0][0] << " static, " << by_object[0][1] << " moving; crosser "
                << by_object[1][0] << " static, " << by_object[1][1] << " moving");
    CHECK(by_object[0][0] >= 10);
    CHECK(by_object[0][1] <= 1);
    CHECK(by_object[1][1] >= 10);
    // The crosser's features near the camera's height move inside their (nearly horizontal)
    // epipolar planes: two views miss some of them (measured 1 of 20), three rays none.
    if (std::string(method) == "ray_bundle") CHECK(by_object[1][0] == 0);
    else CHECK(by_object[1][0] <= 5);
  }
}

TEST_CASE("an object that starts to move leaves the map for trackers", "[classify][scenario]") {
  // scenarios/start_moving.yaml, 4 runs (seed 4): the cart stands still for 8 s, its features
  // are classified static and mapped; when it rolls, the consistency watch takes them out of
  // the map and the classifier calls them moving. Measured with 10 runs: 156 first
  // classifications static, no cart feature in a final map, camera ANEES in band 0.954 (with
  // suspended re-tests, the mean-innovation watch and static decisions lapsing after 240
  // frames; without the lapse two cart features were mapped late on stale static decisions).
  const Batch b = runBatch(load("start_moving.yaml", {}), 4, true);
  int first_static = 0, retests = 0, retest_moving = 0, retest_static = 0, mapped_cart = 0;
  for (const sim::RunResult& r : b.results) {
    for (const sim::ClassifiedFeature& f : r.classification) {
      if (f.object != 0) continue;
      if (f.rec.attempt == 0 && f.rec.decision == slam::MotionClass::Static) ++first_static;
      if (f.rec.attempt > 0 && f.rec.cause == "inconsistent") {  // the watch's re-tests, not lapsed decisions
        ++retests;
        retest_moving += f.rec.decision == slam::MotionClass::Moving ? 1 : 0;
        retest_static += f.rec.decision == slam::MotionClass::Static ? 1 : 0;
      }
    }
    for (int obj : r.final_landmark_object) mapped_cart += obj == 0 ? 1 : 0;
  }
  INFO("first static " << first_static << ", re-tests " << retests << " (moving " << retest_moving << ", static "
                       << retest_static << "), cart features in the final maps " << mapped_cart);
  CHECK(first_static >= 20);
  CHECK(retests >= 10);
  CHECK(retest_moving >= retests / 2);
  CHECK(retest_static <= retests / 10);
  CHECK(mapped_cart == 0);
}
