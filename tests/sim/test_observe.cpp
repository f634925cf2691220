// The observability study (sim/observe): ranks from noise-free bearings along the truth of
// the committed scenarios, and the tracker's errors over Monte Carlo runs (fixed seeds:
// scenario seed, run indices 0-19) against them. Rank rule: singular values of the
// column-equilibrated O_k above 1e-5 of the largest, from 4 bearings on (sim/observe.hpp
// says why 1e-5 for Box2D-moved targets).
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "sim/observe.hpp"
#include "sim/scenario_loader.hpp"

namespace {

sim::Scenario scenario(const std::string& file, const std::vector<std::string>& overrides = {}) {
  const sim::LoadResult r = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/" + file, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  return *r.scenario;
}

struct Ranks {
  int min = 8, max = -1, frames = 0;
};

Ranks ranks(const sim::ObserveResult& r) {
  Ranks k;
  for (const sim::ObserveFrame& f : r.frames) {
    if (f.bearings < 4) continue;
    k.min = std::min(k.min, f.truth.rank);
    k.max = std::max(k.max, f.truth.rank);
    ++k.frames;
  }
  return k;
}

sim::ObserveResult observe(const sim::Scenario& s, int runs) {
  sim::ObserveOptions o;
  o.runs = runs;
  o.jobs = 2;
  return sim::observeScenario(s, o);
}

}  // namespace

TEST_CASE("straight: a constant-velocity camera leaves the target unobservable, rank 5 throughout",
          "[observability][scenario]") {
  for (const char* rotation : {"0", "0.3"}) {  // rotation-only hand-shake does not help
    INFO("rotation-only jitter " << rotation << " deg");
    const sim::ObserveResult r = observe(scenario("straight.yaml", {std::string("camera.jitter.rotation_deg=") + rotation}), 0);
    const Ranks k = ranks(r);
    CHECK(k.frames > 400);
    CHECK(k.min == 5);
    CHECK(k.max == 5);
  }
}

TEST_CASE("straight with translational hand-shake: rank 6, and the index grows with the amplitude",
          "[observability][scenario]") {
  double last_index = 0.0;
  for (const char* mm : {"0.5", "1", "2", "4"}) {
    INFO("translation jitter " << mm << " mm");
    const sim::ObserveResult r = observe(scenario("straight.yaml", {std::string("camera.jitter.translation_mm=") + mm}), 0);
    const Ranks k = ranks(r);
    CHECK(k.min == 6);
    CHECK(k.max == 6);
    const double index = r.frames.back().truth.index;
    CHECK(index > 1.5 * last_index);
    last_index = index;
    // The null vector is the true state (the homogeneous scale) to well within a degree.
    CHECK(r.frames.back().truth.null_angle < 1e-3);
  }
}

TEST_CASE("handshake: a still camera with full hand-shake makes the walker observable, rank 6",
          "[observability][scenario]") {
  const sim::ObserveResult r = observe(scenario("handshake.yaml"), 0);
  const Ranks k = ranks(r);
  CHECK(k.frames > 500);
  CHECK(k.min == 6);
  CHECK(k.max == 6);
}

TEST_CASE("straight: the tracker's range error does not converge without translational shake and does with it",
          "[observability][statistical][scenario]") {
  // 20 runs each. Without translational jitter the final position RMSE stays above half of
  // its value at frame 30 and far above the jittered ones; with 2 and 4 mm it falls below a
  // fifth of it (measured: 0.61 without, 0.11 and 0.06 with), and more shake means a smaller
  // error and a smaller bound.
  std::vector<double> final_rmse, final_bound;
  std::vector<int> converged_runs;  // position sd below a tenth of the distance within 15 s
  for (const char* mm : {"0", "2", "4"}) {
    INFO("translation jitter " << mm << " mm");
    const sim::ObserveResult r = observe(scenario("straight.yaml", {std::string("camera.jitter.translation_mm=") + mm}), 20);
    const sim::ObserveFrame& early = r.frames[30];
    const sim::ObserveFrame& last = r.frames.back();
    INFO("RMSE at frame 30 " << early.rmse_position << " m, at the end " << last.rmse_position << " m over "
                             << last.runs_scored << " runs; bound " << last.pcrb_position << " m");
    REQUIRE(last.runs_scored >= 15);
    int converged = 0;
    for (int c : r.converge_frames) converged += c >= 0 ? 1 : 0;
    INFO("runs whose position sd fell below a tenth of the distance: " << converged);
    converged_runs.push_back(converged);
    if (std::string(mm) == "0") {
      CHECK(last.rmse_position > 0.5 * early.rmse_position);
    } else {
      CHECK(last.rmse_position < 0.2 * early.rmse_position);
    }
    // No estimator beats the bound by more than Monte Carlo error (20 runs: MSE within ~30%).
    CHECK(last.rmse_position > 0.7 * last.pcrb_position);
    final_rmse.push_back(last.rmse_position);
    final_bound.push_back(last.pcrb_position);
  }
  CHECK(final_rmse[0] > 5.0 * final_rmse[1]);
  CHECK(final_rmse[1] > final_rmse[2]);
  CHECK(final_bound[0] > final_bound[1]);
  CHECK(final_bound[1] > final_bound[2]);
  CHECK(converged_runs[0] == 0);  // measured: 0, 6 and 19 of 20
  CHECK(converged_runs[1] > 0);
  CHECK(converged_runs[2] > converged_runs[1]);
}

TEST_CASE("observe refuses a scenario without trackers to run and an unknown feature", "[observability][unit]") {
  sim::ObserveOptions o;
  o.runs = 2;
  CHECK_THROWS_AS(sim::observeScenario(scenario("room_static.yaml", {"duration=1"}), o), sim::ObserveError);
  o.runs = 0;
  o.feature = 3;  // a static point
  CHECK_THROWS_AS(sim::observeScenario(scenario("straight.yaml", {"duration=1"}), o), sim::ObserveError);
}

TEST_CASE("handshake, known camera: the tracker's ANEES is inside its band for 90% of the track after its first 10 frames",
          "[observability][bot][statistical][scenario]") {
  // 100 runs (run indices 0-99, seed 3), the truth-sampled prior, the watched feature's
  // tracker scored in the world frame (6 dof: position and velocity) against the two-sided
  // 95% band for the runs that have it at each frame. Measured: 0.996 of 554 frames.
  sim::ObserveOptions o;
  o.runs = 100;
  o.jobs = 2;
  const sim::Scenario s = scenario("handshake.yaml");
  const sim::ObserveResult r = sim::observeScenario(s, o);
  const nlohmann::json j = sim::observeSummary(s, r);
  INFO(j.dump(2));
  REQUIRE(j["tracker"].is_object());
  CHECK(j["tracker"]["anees_settled"]["frames"].get<int>() > 500);
  CHECK(j["tracker"]["anees_settled"]["fraction_inside"].get<double>() >= 0.9);
  CHECK(j["tracker"]["runs_scored"].get<int>() >= 50);  // at the end of the track (frame 577), 56
}
