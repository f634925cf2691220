// estimator.type vislam in a scenario (sim/estimator_factory.cpp): the stereo pair, the
// velocity IMU's mount as T_imu_cam and W matched to its densities. Checked on the committed
// vislam_loop scenario: dead reckoning and localisation on the known map are consistent over
// seeded runs (a wrong camera-IMU transform or W gives NEES in the hundreds), the keys are
// checked, and what the estimator needs is asked for by name.
#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"

namespace {

const std::string kLoop = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/vislam_loop.yaml";

sim::Scenario loop(const std::vector<std::string>& overrides) {
  sim::LoadResult r = sim::loadScenarioFile(kLoop, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(r.ok());
  return *r.scenario;
}

// Mean over runs and frames of the pose NEES (6 dof).
double meanPoseNees(const sim::Scenario& s, int runs) {
  double sum = 0.0;
  long n = 0;
  for (int k = 0; k < runs; ++k) {
    sim::RunOptions o;
    o.run = static_cast<std::uint64_t>(k);
    const sim::RunResult r = sim::runEstimator(s, o);
    REQUIRE_FALSE(r.diverged);
    for (const sim::FrameMetrics& m : r.frames)
      if (std::isfinite(m.nees_pose)) sum += m.nees_pose, ++n;
  }
  REQUIRE(n > 0);
  return sum / static_cast<double>(n);
}

}  // namespace

TEST_CASE("vislam in a scenario: dead reckoning and localisation are consistent on vislam_loop", "[vislam][scenario][statistical]") {
  // 3 runs (seed 1, runs 0-2) of 15 s = 151 frames. The frames of a run are correlated, so the
  // mean NEES over 453 frames scatters more than chi-square(453 x 6) / 453; it is asserted inside
  // [3, 9] around its expectation 6: a bound that a filter off by a factor of 1.5 in sd fails.
  for (const char* mode : {"dead_reckoning", "localize"}) {
    INFO(mode);
    const double m = meanPoseNees(loop({"duration=15", std::string("estimator.vislam.mode=") + mode}), 3);
    INFO("mean pose NEES " << m);
    CHECK(m > 3.0);
    CHECK(m < 9.0);
  }
}

TEST_CASE("vislam in a scenario: the stereo pair and a velocity IMU are asked for by name, keys checked", "[vislam][scenario]") {
  sim::Scenario s = loop({"duration=1", "sensors=[]"});
  CHECK_THROWS_WITH(sim::runEstimator(s, sim::RunOptions{}), Catch::Contains("needs an IMU with 'output: velocity'"));
  // A scenario without the pair (an empty `stereo:` section is a pair with the defaults).
  sim::LoadResult mono = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml",
                                               {"duration=1", "estimator.type=vislam",
                                                "sensors=[{imu: {output: velocity}}]"});
  REQUIRE(mono.ok());
  CHECK_THROWS_WITH(sim::runEstimator(*mono.scenario, sim::RunOptions{}), Catch::Contains("needs the stereo pair"));
  auto errorsOf = [](const std::vector<std::string>& overrides) {
    sim::LoadResult r = sim::loadScenarioFile(kLoop, overrides);
    std::string all;
    for (const auto& e : r.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(errorsOf({"estimator.vislam.mode=slammy"}).find("did you mean 'slam'") != std::string::npos);
  CHECK(errorsOf({"estimator.vislam.grid=[0, 4]"}).find("estimator.vislam.grid") != std::string::npos);
  CHECK(errorsOf({"estimator.vislam.max_landmarks=3000"}).find("max_landmarks") != std::string::npos);
  CHECK(errorsOf({"estimator.vislam.error_form=body"}).find("estimator.vislam.landmarks: landmarks anchored_inverse_depth needs error_form invariant") !=
        std::string::npos);
  CHECK(errorsOf({"estimator.vislam.error_form=body", "estimator.vislam.landmarks=xyz"}).empty());
  CHECK(errorsOf({"estimator.vislam.twist_integration=midpoint"}).find("twist_integration") != std::string::npos);
  CHECK(errorsOf({"estimator.vislam.update_iterations=0"}).find("update_iterations") != std::string::npos);
  CHECK(errorsOf({"estimator.vislam.process_noise={linear_velocity_density: 0.1}"}).find("angular_velocity_density") !=
        std::string::npos);
  // The summary says what fixes the gauge.
  const sim::Scenario ok = loop({"duration=1"});
  const sim::RunResult r = sim::runEstimator(ok, sim::RunOptions{});
  const nlohmann::json j = sim::runSummary(ok, r);
  CHECK(j["estimator"].get<std::string>().find("vislam") == 0);
  CHECK(j["gauge"].get<std::string>().find("initial pose prior") == 0);
}

namespace {

// The fraction of frames whose pose ANEES over `runs` runs lies in its two-sided 95% band, and
// the pooled ANEES, for a scenario and seed (as `slambot mc` computes them).
std::pair<double, double> poseBand(const sim::Scenario& base, std::uint64_t seed, int runs) {
  sim::Scenario s = base;
  s.seed = seed;
  std::vector<double> sum;
  for (int k = 0; k < runs; ++k) {
    sim::RunOptions o;
    o.run = static_cast<std::uint64_t>(k);
    const sim::RunResult r = sim::runEstimator(s, o);
    REQUIRE_FALSE(r.diverged);
    if (sum.empty()) sum.assign(r.frames.size(), 0.0);
    for (std::size_t i = 0; i < r.frames.size(); ++i) sum[i] += r.frames[i].nees_pose;
  }
  const boost::math::chi_squared dist(6.0 * runs);
  const double lo = boost::math::quantile(dist, 0.025) / runs, hi = boost::math::quantile(dist, 0.975) / runs;
  int in = 0;
  double pooled = 0.0;
  for (double v : sum) {
    in += v / runs >= lo && v / runs <= hi;
    pooled += v / runs / static_cast<double>(sum.size());
  }
  return {static_cast<double>(in) / static_cast<double>(sum.size()), pooled};
}

const std::string kRoom = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/vislam_room.yaml";

sim::Scenario room(const std::vector<std::string>& overrides) {
  sim::LoadResult r = sim::loadScenarioFile(kRoom, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(r.ok());
  return *r.scenario;
}

}  // namespace

TEST_CASE("vislam SLAM, invariant form, on the hand-held vislam_room: pose ANEES in its band", "[vislam][scenario][statistical]") {
  // 4 runs of 10 s (301 frames at 30 Hz) at seed 1: the fraction of frames in the
  // two-sided 95% band of 4 runs is asserted >= 0.8 (frames are correlated; 50 runs in the
  // [slow] case below), and the body form, whose unobservable directions gain information,
  // is shown to fall below the invariant form on the same runs.
  // The committed settings (anchored inverse-depth landmarks, trapezoidal twist), then the two
  // error forms with XYZ landmarks and the hold (the body form has no anchored landmarks).
  const auto committed = poseBand(room({"duration=10"}), 1, 4);
  const std::string xyz = "estimator.vislam.landmarks=xyz", hold = "estimator.vislam.twist_integration=hold";
  const auto inv = poseBand(room({"duration=10", xyz, hold}), 1, 4);
  const auto body = poseBand(room({"duration=10", xyz, hold, "estimator.vislam.error_form=body"}), 1, 4);
  INFO("committed: " << committed.first << " of frames in band, ANEES " << committed.second << "; invariant xyz: "
                     << inv.first << ", " << inv.second << "; body xyz: " << body.first << ", " << body.second);
  CHECK(committed.first >= 0.8);
  CHECK(inv.first >= 0.8);
  CHECK(body.second > inv.second);
}

TEST_CASE("vislam SLAM on vislam_room over 50 runs: >= 90% of frames in the 95% band at two seeds", "[vislam][scenario][statistical][slow]") {
  // Measured (slambot mc, 50 runs, 601 frames, band [5.08, 7.00]), committed settings: seed 1
  // 99.5% of frames in band, ANEES 6.19; seed 2 93.5%, 6.50. XYZ landmarks with the hold:
  // 100% / 6.09 and 91.3% / 6.56; body form (XYZ) at seed 1: 16.5%, 7.58.
  for (std::uint64_t seed : {1u, 2u}) {
    const auto b = poseBand(room({}), seed, 50);
    INFO("seed " << seed << ": " << b.first << " of frames in band, ANEES " << b.second);
    CHECK(b.first >= 0.9);
  }
}

TEST_CASE("vislam SLAM on vislam_loop over 50 runs: >= 90% of frames in the 95% band at two seeds", "[vislam][scenario][statistical][slow]") {
  // The bar on the vehicle scenario. Measured (slambot mc, 50 runs, 401 frames, band
  // [5.08, 7.00], the committed settings: anchored inverse depth, trapezoid, max_depth 100 m):
  // seed 1 99.8% of frames in band, ANEES 5.88; seed 2 99.8%, 6.23. With the filter's cut at
  // the sensor's 40 m (a selection on the measured disparity): 93.0% and 82.8%.
  for (std::uint64_t seed : {1u, 2u}) {
    const auto b = poseBand(loop({}), seed, 50);
    INFO("seed " << seed << ": " << b.first << " of frames in band, ANEES " << b.second);
    CHECK(b.first >= 0.9);
  }
}

TEST_CASE("vislam localisation on the known map over 50 runs: >= 90% of frames in the 95% band, both scenarios, two seeds", "[vislam][scenario][statistical][slow]") {
  // Measured (slambot mc --set estimator.vislam.mode=localize, 50 runs): vislam_loop 95.8% /
  // 96.5% of frames in band (ANEES 6.00 / 6.03) at seeds 1 / 2; vislam_room 95.0% / 95.5%
  // (6.01 / 6.04).
  for (std::uint64_t seed : {1u, 2u}) {
    for (const bool vehicle : {true, false}) {
      const std::vector<std::string> o = {"estimator.vislam.mode=localize"};
      const auto b = poseBand(vehicle ? loop(o) : room(o), seed, 50);
      INFO((vehicle ? "vislam_loop" : "vislam_room") << ", seed " << seed << ": " << b.first << " of frames in band, ANEES " << b.second);
      CHECK(b.first >= 0.9);
    }
  }
}
