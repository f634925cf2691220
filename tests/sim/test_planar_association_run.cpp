// Unknown data association on the planar robot through the run loop (estimator.association,
// docs/planar-slam.md section 16): without clutter JCBB pairs every return as the ids would,
// so the run is the known-association run bit for bit; with clutter and dropout its counts are
// checked against the sensor's truth; the schema refuses it where it is not built.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"

namespace {

sim::Scenario load(const std::vector<std::string>& overrides) {
  const sim::LoadResult lr =
      sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/huang_circles.yaml", overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.ok());
  return *lr.scenario;
}

}  // namespace

TEST_CASE("huang_circles: JCBB and nearest neighbour without clutter give the known-association run bit for bit",
          "[planar][association][scenario]") {
  // 300 s of Huang's circles (seed 1, run 0), the generator's returns (no clutter): every
  // return must be paired with its own landmark, so the filter sees the same batches.
  // fej_ekf (consistent here) and gates of 0.99999: a consistent filter's own returns fall
  // outside it once in 1e5, so no pole starts a second landmark. Without clutter nothing is
  // left tentative past its first pairing.
  const sim::RunResult known = sim::runEstimator(load({"duration=300", "estimator.type=fej_ekf"}), {});
  for (const char* method : {"jcbb", "nn"}) {
    INFO(method);
    const sim::RunResult r = sim::runEstimator(
        load({"duration=300", "estimator.type=fej_ekf",
              std::string("estimator.association={method: ") + method + ", gate_probability: 0.99999, joint_probability: 0.99999}"}),
        {});
    REQUIRE(r.association);
    const slam::AssociationCounts& c = *r.association;
    INFO("returns " << c.returns << ", paired " << c.paired << ", correct " << c.correct << ", new " << c.new_landmarks);
    CHECK(c.clutter == 0);
    CHECK(c.wrong == 0);
    CHECK(c.dropped == 0);
    CHECK(c.new_duplicates == 0);
    CHECK(c.removed == 0);
    CHECK(c.new_landmarks == 20);  // Huang's 20 landmarks, each started once
    CHECK(c.correct == c.returns - 20);
    REQUIRE(r.frames.size() == known.frames.size());
    for (std::size_t k = 0; k < r.frames.size(); ++k) {
      const double a = r.frames[k].nees_pose, b = known.frames[k].nees_pose;
      if (std::isnan(a) || std::isnan(b)) {
        CHECK(std::isnan(a) == std::isnan(b));
        continue;
      }
      CHECK(a == b);
    }
  }
  CHECK_FALSE(known.association);
}

TEST_CASE("huang_circles with clutter and dropout: JCBB's counts against the truth", "[planar][association][scenario][box2d]") {
  // The sensor model (robot.truth: box2d) with Huang's range and noise, dropout 0.2 and one
  // clutter return a scan on average (seed 1, run 0, 300 s), fej_ekf, default gates (0.99).
  // Clutter is uniform over the sensor's annulus: about 8% of it lands inside some landmark's
  // gate and is fused (measured 24 of 300); the rest starts tentative landmarks, which the
  // confirmation rule (2 returns within 5 scans) removes when nothing pairs with them again.
  // The bounds have about twice the measured figures as margin: mistakes (wrong pairings and
  // clutter fused) 3.3% of the pairings, a pole's returns missed 1.5%, clutter landmarks
  // removed 246 of 270.
  const sim::RunResult r = sim::runEstimator(
      load({"duration=300", "estimator.type=fej_ekf", "robot.truth=box2d",
            "robot.sensor={dropout: 0.2, clutter_per_scan: 1}", "estimator.association={method: jcbb}"}),
      {});
  REQUIRE_FALSE(r.diverged);
  REQUIRE(r.association);
  const slam::AssociationCounts& c = *r.association;
  INFO("returns " << c.returns << ", clutter " << c.clutter << ", paired " << c.paired << ", correct " << c.correct
                  << ", wrong " << c.wrong << ", clutter paired " << c.clutter_paired << ", new " << c.new_landmarks
                  << " (duplicates " << c.new_duplicates << ", clutter " << c.new_clutter << "), dropped " << c.dropped
                  << " (clutter " << c.dropped_clutter << "), removed " << c.removed << " (clutter "
                  << c.removed_clutter << ")");
  CHECK(c.scans == 301);  // t = 0, 1, ..., 300 s
  // Every return is accounted for once.
  CHECK(c.returns == c.paired + c.new_landmarks + c.dropped);
  CHECK(c.paired == c.correct + c.wrong + c.clutter_paired);
  CHECK(c.clutter == c.clutter_paired + c.new_clutter + c.dropped_clutter);
  CHECK(c.clutter == Approx(301).margin(3 * std::sqrt(301.0)));  // Poisson, mean 1 a scan
  CHECK(static_cast<double>(c.wrong + c.clutter_paired) / c.paired <= 0.07);
  CHECK(static_cast<double>(c.clutter_paired) / c.clutter <= 0.16);
  CHECK(static_cast<double>(c.removed_clutter) / c.new_clutter >= 0.8);
  CHECK(c.removed - c.removed_clutter <= 5);  // real poles removed unconfirmed (dropout, leaving view)
  const long first_inits = c.new_landmarks - c.new_duplicates - c.new_clutter;
  const long pole_returns = c.returns - c.clutter;
  CHECK(static_cast<double>(pole_returns - first_inits - c.correct) / (pole_returns - first_inits) <= 0.03);
  // The map left: every pole once, few clutter landmarks (named from 1000000 on).
  int poles = 0, other = 0;
  for (const auto& l : r.final_landmarks) (l.id < 1000000 ? poles : other) += 1;
  INFO("final map: " << poles << " poles, " << other << " others");
  CHECK(poles <= 20);
  CHECK(poles >= 18);
  CHECK(other <= 40);
}

TEST_CASE("the scenario schema checks estimator.association", "[planar][association][unit]") {
  const std::string file = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/huang_circles.yaml";
  auto errors = [&](const std::vector<std::string>& ov) {
    const sim::LoadResult lr = sim::loadScenarioFile(file, ov);
    std::string all;
    for (const auto& e : lr.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(errors({"estimator.type=fej_ekf", "estimator.association={method: jcbb, joint_probability: 0.95}"}).empty());
  CHECK_THAT(errors({"estimator.type=ideal_ekf", "estimator.association={method: nn}"}),
             Catch::Contains("association") && Catch::Contains("ideal_ekf"));
  CHECK_THAT(errors({"estimator.type=fastslam", "estimator.association={method: jcbb}"}), Catch::Contains("fastslam"));
  CHECK_THAT(errors({"estimator.type=ekf_slam", "estimator.association={method: greedy}"}), Catch::Contains("greedy"));
  CHECK_THAT(errors({"estimator.type=ekf_slam", "estimator.association={method: jcbb, gate_probability: 1}"}),
             Catch::Contains("gate_probability"));
  CHECK_THAT(errors({"estimator.type=ekf_slam", "estimator.association={gate_probability: 0.9}"}),
             Catch::Contains("method"));
  CHECK(errors({"estimator.type=oc_ekf", "estimator.association=nn"}).empty());
  CHECK(errors({"estimator.type=ekf_slam", "estimator.association=known"}).empty());
  // A camera scenario takes `known` only, as before.
  const std::string room = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml";
  auto room_errors = [&](const std::vector<std::string>& ov) {
    const sim::LoadResult lr = sim::loadScenarioFile(room, ov);
    std::string all;
    for (const auto& e : lr.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(room_errors({"estimator.association=known"}).empty());
  CHECK_THAT(room_errors({"estimator.association=jcbb"}), Catch::Contains("measurements' ids"));
  CHECK_THAT(room_errors({"estimator.association=greedy"}), Catch::Contains("expected 'known'"));
}
