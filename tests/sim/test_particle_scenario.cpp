// `estimator.landmark: particle_xyz` and `estimator.particle` in a scenario: the keys reach
// MonoSlamOptions, bad values are refused with the field path, another landmark given later
// turns the delayed initialisation off, a run reports its feature_init counters in
// summary.json (docs/scenario-format.md, docs/output-formats.md), and a batch gives the same
// bytes with one and two worker threads.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/montecarlo.hpp"
#include "sim/scenario_loader.hpp"
#include "tests/support/files.hpp"

namespace {

sim::LoadResult roomStatic(const std::vector<std::string>& overrides) {
  return sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_static.yaml", overrides);
}

std::string allErrors(const sim::LoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += sim::formatDiagnostic(e) + "\n";
  return s;
}

}  // namespace

TEST_CASE("particle_xyz and its keys reach the filter options", "[scenario][particle]") {
  const sim::LoadResult r = roomStatic({"estimator.landmark=particle_xyz", "estimator.particle.count=50",
                                        "estimator.particle.min_depth=0.3", "estimator.particle.max_depth=12",
                                        "estimator.particle.prune_probability=0.1", "estimator.particle.convert_ratio=0.2",
                                        "estimator.particle.max_failed_matches=4", "estimator.particle.max_attempts=12"});
  INFO(allErrors(r));
  REQUIRE(r.ok());
  const slam::MonoSlamOptions& o = r.scenario->estimator.monoslam;
  CHECK(o.particle_depth_init);
  CHECK(o.landmark == slam::LandmarkKind::Xyz);
  CHECK(o.particle.particles == 50);
  CHECK(o.particle.min_depth == 0.3);
  CHECK(o.particle.max_depth == 12.0);
  CHECK(o.particle.prune_probability == 0.1);
  CHECK(o.particle.convert_ratio == 0.2);
  CHECK(o.particle.max_failed_matches == 4);
  CHECK(o.particle.max_attempts == 12);

  // The committed file's own landmark, and a later override, leave it off.
  const sim::LoadResult plain = roomStatic({});
  REQUIRE(plain.ok());
  CHECK_FALSE(plain.scenario->estimator.monoslam.particle_depth_init);
  const sim::LoadResult back = roomStatic({"estimator.landmark=particle_xyz", "estimator.landmark=inverse_depth"});
  REQUIRE(back.ok());
  CHECK_FALSE(back.scenario->estimator.monoslam.particle_depth_init);
  CHECK(back.scenario->estimator.monoslam.landmark == slam::LandmarkKind::InverseDepth);
}

TEST_CASE("bad particle keys are refused with the field path", "[scenario][particle]") {
  struct Case {
    std::string set, path;
  };
  for (const Case& c : {Case{"estimator.particle.max_depth=0.4", "estimator.particle.max_depth"},
                        Case{"estimator.particle.prune_probability=1", "estimator.particle.prune_probability"},
                        Case{"estimator.particle.count=0", "estimator.particle.count"},
                        Case{"estimator.particle.convert_ratio=-1", "estimator.particle.convert_ratio"},
                        Case{"estimator.particle.max_failed_matches=0", "estimator.particle.max_failed_matches"},
                        Case{"estimator.particle.particles=10", "estimator.particle.particles"}}) {
    const sim::LoadResult r = roomStatic({"estimator.landmark=particle_xyz", c.set});
    INFO(c.set << "\n" << allErrors(r));
    REQUIRE_FALSE(r.ok());
    bool found = false;
    for (const sim::Diagnostic& d : r.errors) found = found || d.path == c.path;
    CHECK(found);
  }
}

TEST_CASE("a particle_xyz run reports its feature initialisation in summary.json", "[scenario][particle]") {
  const sim::LoadResult lr = roomStatic({"duration=2", "estimator.landmark=particle_xyz"});
  REQUIRE(lr.ok());
  sim::RunOptions o;
  const sim::RunResult r = sim::runEstimator(*lr.scenario, o);
  REQUIRE_FALSE(r.diverged);
  const slam::FeatureInitCounts& c = r.feature_init;
  REQUIRE(c.valid);
  CHECK(c.started > 0);
  CHECK(c.converted > 0);
  CHECK(c.converted + c.given_up <= c.started);
  CHECK(c.lost_in_init >= c.given_up);
  CHECK(c.first_updates <= c.converted);
  // A converted feature is first updated in the frame after its conversion at the earliest,
  // and conversion needs at least one frame after the ray's own.
  CHECK(c.first_update_frames >= 2L * c.first_updates);
  const nlohmann::json j = sim::runSummary(*lr.scenario, r);
  CHECK(j["landmark"] == "particle_xyz");
  CHECK(j["feature_init"]["started"] == c.started);
  CHECK(j["feature_init"]["converted"] == c.converted);
  CHECK(j["feature_init"]["lost_in_init"] == c.lost_in_init);

  // The undelayed default: every started feature is a map feature at once, first updated in
  // the next frame at the earliest.
  const sim::LoadResult ld = roomStatic({"duration=2"});
  REQUIRE(ld.ok());
  const sim::RunResult u = sim::runEstimator(*ld.scenario, o);
  REQUIRE(u.feature_init.valid);
  CHECK(u.feature_init.converted == 0);
  CHECK(u.feature_init.given_up == 0);
  CHECK(u.feature_init.first_updates > 0);
  CHECK(u.feature_init.first_update_frames >= u.feature_init.first_updates);
  CHECK(sim::runSummary(*ld.scenario, u)["landmark"] == "inverse_scaling");
}

TEST_CASE("a particle_xyz batch with 1 and with 2 worker threads gives the same bytes", "[scenario][particle][montecarlo]") {
  namespace fs = std::filesystem;
  const sim::LoadResult lr = roomStatic({"duration=2", "estimator.landmark=particle_xyz"});
  REQUIRE(lr.ok());
  const fs::path base = fs::temp_directory_path() / ("slambot_particle_jobs_" + std::to_string(::getpid()));
  fs::remove_all(base);
  for (int jobs : {1, 2}) {
    sim::BatchOptions o;
    o.out = (base / std::to_string(jobs)).string();
    o.runs = 4;
    o.jobs = jobs;
    o.overrides = {"duration=2", "estimator.landmark=particle_xyz"};
    CHECK(sim::runBatch(*lr.scenario, o).ran == 4);
  }
  for (const char* f : {"anees.csv", "mc_summary.json"}) CHECK(slambot_test::slurp(base / "1" / f) == slambot_test::slurp(base / "2" / f));
  for (int r = 0; r < 4; ++r) {
    const fs::path run = fs::path("runs") / sim::runFolderName(r);
    for (const char* f : {"metrics.csv", "summary.json", "landmarks.csv", "est_cam.tum"}) {
      INFO(run.string() << "/" << f);
      CHECK(slambot_test::slurp(base / "1" / run / f) == slambot_test::slurp(base / "2" / run / f));
    }
  }
  fs::remove_all(base);
}
