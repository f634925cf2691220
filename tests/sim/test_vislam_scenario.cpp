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

TEST_CASE("vislam in a scenario: the stereo pair and a velocity IMU are asked for by name; keys checked", "[vislam][scenario]") {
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
  CHECK(errorsOf({"estimator.vislam.process_noise={linear_velocity_density: 0.1}"}).find("angular_velocity_density") !=
        std::string::npos);
  // The summary says what fixes the gauge.
  const sim::Scenario ok = loop({"duration=1"});
  const sim::RunResult r = sim::runEstimator(ok, sim::RunOptions{});
  const nlohmann::json j = sim::runSummary(ok, r);
  CHECK(j["estimator"].get<std::string>().find("vislam") == 0);
  CHECK(j["gauge"].get<std::string>().find("initial pose prior") == 0);
}
