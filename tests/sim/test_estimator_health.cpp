// The estimator's own health check, which needs no truth (issue 13, probe 7): divergence was
// caught only when the covariance broke down, so runs with pose NEES 5e9 (1e-6 px noise),
// 1.5e4 (every measurement an outlier) and 1.8e3 (process noise 1e-9) reported
// "diverged": false and nothing else. The windowed innovation tests (NIS against its
// chi-square bound, and the share the gate rejects) flag them "inconsistent", with the frame, while the committed scenario's normal runs stay "ok"; mc counts the inconsistent
// runs and --fail-on-inconsistent exits 3.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "tests/support/command.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kRoomStatic = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml";

sim::Scenario room(std::vector<std::string> overrides) {
  sim::LoadResult r = sim::loadScenarioFile(kRoomStatic, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(r.scenario);
  return *r.scenario;
}

nlohmann::json healthOf(const std::vector<std::string>& overrides, std::uint64_t run = 0, double* pose_nees = nullptr) {
  const sim::Scenario s = room(overrides);
  sim::RunOptions o;
  o.run = run;
  const sim::RunResult r = sim::runEstimator(s, o);
  const nlohmann::json j = sim::runSummary(s, r);
  if (pose_nees) *pose_nees = j["mean_nees"]["pose"].is_number() ? j["mean_nees"]["pose"].get<double>() : NAN;
  return j["health"];
}

}  // namespace

TEST_CASE("the innovation health check flags the runs the probe found, without the truth", "[scenario][health]") {
  struct Probe {
    const char* what;
    std::vector<std::string> overrides;
  };
  const std::vector<Probe> probes = {
      {"1e-6 px noise", {"duration=5", "sensor.pixel_sigma_px=1e-6"}},
      {"every measurement an outlier", {"duration=5", "sensor.outlier_rate=1"}},
      {"process noise 1e-9",
       {"duration=5", "estimator.process_noise.linear_acc=1e-9", "estimator.process_noise.angular_acc=1e-9"}},
  };
  for (const Probe& p : probes) {
    INFO(p.what);
    double nees = NAN;
    const nlohmann::json h = healthOf(p.overrides, 0, &nees);
    INFO(h.dump());
    CHECK(nees > 100.0);  // the truth agrees: far outside any band
    CHECK(h["outcome"] == "inconsistent");
    REQUIRE(h["frame"].is_number_integer());
    CHECK(h["frame"].get<int>() >= 0);
    CHECK(h["frame"].get<int>() < 60);  // within 2 s
    CHECK(h["frame"] == h["innovation_test"]["first_failed_frame"]);
    CHECK(h["reason"].get<std::string>().find("innovation test") != std::string::npos);
    CHECK(h["innovation_test"]["window"] == 20);
    CHECK(h["innovation_test"]["windows_failed"].get<int>() > 0);
  }
}

TEST_CASE("slambot run prints the health verdict", "[cli][health]") {
  const fs::path d = fs::temp_directory_path() / ("slambot_health_run_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const slambot_test::CommandResult bad = slambot_test::runSlambot("run " + kRoomStatic + " --out " + d.string() +
                                                                   " --set duration=1 --set sensor.pixel_sigma_px=1e-6");
  INFO(bad.out);
  CHECK(bad.code == 0);
  CHECK(bad.out.find("health        inconsistent from frame 1") != std::string::npos);
  fs::remove_all(d);
  const slambot_test::CommandResult good =
      slambot_test::runSlambot("run " + kRoomStatic + " --out " + d.string() + " --set duration=1");
  INFO(good.out);
  CHECK(good.out.find("health        ok\n") != std::string::npos);
  fs::remove_all(d);
}

TEST_CASE("the innovation health check passes the committed room_static runs", "[scenario][health][statistical]") {
  // Ten whole runs (20 s, 601 frames) of the committed scenario, seed 1, runs 0-9. With the
  // default rule (window 20, alpha 1e-6) 200 runs gave no false alarm (docs/consistency.md
  // sec. 5), so one here is a regression, not chance (P < 0.1 at a true rate of 1%).
  for (std::uint64_t run = 0; run < 10; ++run) {
    INFO("run " << run);
    const nlohmann::json h = healthOf({}, run);
    INFO(h.dump());
    CHECK(h["outcome"] == "ok");
    CHECK(h["frame"].is_null());
    CHECK(h["innovation_test"]["windows_tested"] == 601);
    CHECK(h["innovation_test"]["windows_failed"] == 0);
  }
}

TEST_CASE("the health window, NIS alpha and gated share are scenario keys, and window 0 turns the check off", "[scenario][health]") {
  const nlohmann::json off = healthOf({"duration=2", "sensor.pixel_sigma_px=1e-6", "estimator.health.window=0"});
  CHECK(off["outcome"] == "ok");
  CHECK(off["innovation_test"].is_null());
  const nlohmann::json w5 = healthOf({"duration=2", "estimator.health.window=5", "estimator.health.nis_alpha=0.001"});
  CHECK(w5["innovation_test"]["window"] == 5);
  CHECK(w5["innovation_test"]["nis_alpha"] == 0.001);
  CHECK(w5["innovation_test"]["max_gated_fraction"] == 0.5);
  sim::LoadResult bad = sim::loadScenarioFile(kRoomStatic, {"estimator.health.nis_alpha=1"});
  REQUIRE_FALSE(bad.errors.empty());
  CHECK(sim::formatDiagnostic(bad.errors[0]).find("estimator.health.nis_alpha") != std::string::npos);
  bad = sim::loadScenarioFile(kRoomStatic, {"estimator.health.windw=3"});
  REQUIRE_FALSE(bad.errors.empty());
  CHECK(sim::formatDiagnostic(bad.errors[0]).find("window") != std::string::npos);  // the closest key
}

TEST_CASE("mc counts inconsistent runs beside diverged ones, and --fail-on-inconsistent exits 3", "[cli][montecarlo][health]") {
  const fs::path d = fs::temp_directory_path() / ("slambot_health_mc_" + std::to_string(::getpid()));
  fs::remove_all(d);
  const std::string args =
      "mc " + kRoomStatic + " --runs 3 --jobs 2 --out " + d.string() + " --set duration=2 --set sensor.outlier_rate=1";
  const slambot_test::CommandResult r = slambot_test::runSlambot(args);
  INFO(r.out);
  CHECK(r.code == 0);  // inconsistent runs are results: scored, counted, listed
  CHECK(r.out.find("3 completed, 0 diverged, 3 inconsistent") != std::string::npos);
  CHECK(r.out.find("inconsistent run 0 at frame") != std::string::npos);
  CHECK(r.out.find("0 of 3 planned runs healthy") != std::string::npos);
  std::ifstream in(d / "mc_summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["inconsistent"]["count"] == 3);
  CHECK(j["coverage"]["runs_inconsistent"] == 3);
  CHECK(j["inconsistent"]["runs"][0]["reason"].get<std::string>().find("innovation test") != std::string::npos);
  const slambot_test::CommandResult strict = slambot_test::runSlambot(args + " --resume --fail-on-inconsistent");
  INFO(strict.out);
  CHECK(strict.code == 3);
  CHECK(strict.out.find("--fail-on-inconsistent") != std::string::npos);
  fs::remove_all(d);
  // A healthy batch passes the same flag.
  const slambot_test::CommandResult ok = slambot_test::runSlambot("mc " + kRoomStatic + " --runs 2 --jobs 2 --out " +
                                                                  d.string() + " --set duration=2 --fail-on-inconsistent");
  INFO(ok.out);
  CHECK(ok.code == 0);
  fs::remove_all(d);
}

TEST_CASE("run and replay exit 3 with --fail-on-diverged or --fail-on-inconsistent, and still write the run", "[cli][health]") {
  // Before: `run` exited 0 whatever the run's outcome, so a script could not tell.
  const fs::path d = fs::temp_directory_path() / ("slambot_health_run_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string diverging = " --set duration=2 --set sensor.pixel_sigma_px=0";
  slambot_test::CommandResult r = slambot_test::runSlambot("run " + kRoomStatic + diverging);
  INFO(r.out);
  CHECK(r.code == 0);  // a diverged run is a result
  r = slambot_test::runSlambot("run " + kRoomStatic + diverging + " --fail-on-diverged --out " + (d / "div").string());
  INFO(r.out);
  CHECK(r.code == 3);
  CHECK(r.out.find("the run diverged at frame") != std::string::npos);
  CHECK(fs::exists(d / "div" / "summary.json"));
  // Inconsistent, not diverged: every measurement an outlier.
  const std::string outliers = " --set duration=2 --set sensor.outlier_rate=1";
  r = slambot_test::runSlambot("run " + kRoomStatic + outliers + " --fail-on-diverged");
  INFO(r.out);
  CHECK(r.code == 0);
  r = slambot_test::runSlambot("run " + kRoomStatic + outliers + " --fail-on-inconsistent");
  INFO(r.out);
  CHECK(r.code == 3);
  CHECK(r.out.find("the run is inconsistent from frame") != std::string::npos);
  // A healthy run passes both; replay takes the same flags.
  r = slambot_test::runSlambot("run " + kRoomStatic + " --set duration=2 --fail-on-inconsistent");
  INFO(r.out);
  CHECK(r.code == 0);
  r = slambot_test::runSlambot("simulate " + kRoomStatic + outliers + " --out " + (d / "sim").string());
  REQUIRE(r.code == 0);
  r = slambot_test::runSlambot("replay " + (d / "sim").string() + " --fail-on-inconsistent");
  INFO(r.out);
  CHECK(r.code == 3);
  r = slambot_test::runSlambot("replay " + (d / "sim").string());
  CHECK(r.code == 0);
  fs::remove_all(d);
}

TEST_CASE("the bearing-only trackers on a known camera have the innovation health check too", "[scenario][health][bot]") {
  // Before: estimator type bot reported no innovation test at all ("innovation_test": null), so
  // a batch of trackers fed with outliers read as healthy.
  const std::string straight = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/straight.yaml";
  auto healthOfStraight = [&](const std::vector<std::string>& overrides) {
    sim::LoadResult l = sim::loadScenarioFile(straight, overrides);
    REQUIRE(l.ok());
    const sim::RunResult r = sim::runEstimator(*l.scenario, sim::RunOptions{});
    return sim::runSummary(*l.scenario, r)["health"];
  };
  const nlohmann::json ok = healthOfStraight({});
  INFO(ok.dump());
  CHECK(ok["outcome"] == "ok");
  REQUIRE(ok["innovation_test"].is_object());
  CHECK(ok["innovation_test"]["windows_tested"].get<int>() > 100);
  const nlohmann::json bad = healthOfStraight({"sensor.outlier_rate=0.5"});
  INFO(bad.dump());
  CHECK(bad["outcome"] == "inconsistent");
}
