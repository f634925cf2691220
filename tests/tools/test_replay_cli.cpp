// `slambot replay` on folders `slambot simulate` wrote: the same bytes as `slambot run`, and a
// malformed measurement file named by file and line with exit 2.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/command.hpp"

namespace fs = std::filesystem;

namespace {

using Result = slambot_test::CommandResult;
Result run(const std::string& args) { return slambot_test::runSlambot(args); }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_replay_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

const std::string kScenarios = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/";

}  // namespace

TEST_CASE("replay of a simulate folder reproduces run byte for byte", "[cli][replay][scenario]") {
  // One scenario per estimator family: MonoSLAM, MonoSLAMBOT (classifier and trackers on the
  // SLAM camera), bearing-only tracking on the known camera, with a --seed of its own.
  const std::vector<std::string> scenarios = {"room_static", "room_walkers", "handshake"};
  for (const std::string& sc : scenarios) {
    const fs::path sim = scratch(sc + "_sim"), ran = scratch(sc + "_run"), rep = scratch(sc + "_rep");
    const std::string common = kScenarios + sc + ".yaml --set duration=3 --seed 41";
    Result r = run("simulate " + common + " --out " + sim.string());
    INFO(sc << ": " << r.out);
    REQUIRE(r.code == 0);
    r = run("run " + common + " --out " + ran.string());
    REQUIRE(r.code == 0);
    r = run("replay " + sim.string() + " --out " + rep.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    for (const char* f : {"est_cam.tum", "est_cam_cov.txt", "metrics.csv", "truth_cam.tum", "landmarks.csv"}) {
      INFO(sc << " " << f);
      REQUIRE(fs::exists(ran / f));
      CHECK(readText(ran / f) == readText(rep / f));
    }
    if (fs::exists(ran / "classification.csv"))
      CHECK(readText(ran / "classification.csv") == readText(rep / "classification.csv"));
    // Something was estimated and scored, not two empty files.
    CHECK(readText(rep / "metrics.csv").size() > 1000);
    for (const fs::path& p : {sim, ran, rep}) fs::remove_all(p);
  }
}

TEST_CASE("replay names the file and line of a malformed measurement, exit 2, nothing written", "[cli][replay]") {
  const fs::path sim = scratch("bad_sim"), out = scratch("bad_out");
  Result r = run("simulate " + kScenarios + "room_static.yaml --set duration=1 --out " + sim.string());
  REQUIRE(r.code == 0);
  const fs::path meas = sim / "measurements.csv";
  std::istringstream in(readText(meas));
  std::ostringstream edited;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (n == 5) {  // the u cell of the fourth measurement
      std::vector<std::string> cells;
      std::stringstream ss(line);
      std::string c;
      while (std::getline(ss, c, ',')) cells.push_back(c);
      REQUIRE(cells.size() == 6);
      cells[3] = "12.5px";
      line = cells[0];
      for (std::size_t i = 1; i < cells.size(); ++i) line += "," + cells[i];
    }
    edited << line << "\n";
  }
  std::ofstream(meas, std::ios::binary | std::ios::trunc) << edited.str();
  r = run("replay " + sim.string() + " --out " + out.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("measurements.csv:5: column u: expected a number, got '12.5px'") != std::string::npos);
  CHECK(!fs::exists(out));

  // A folder without its scenario.
  fs::remove(sim / "scenario.yaml");
  r = run("replay " + sim.string() + " --out " + out.string());
  CHECK(r.code == 2);
  CHECK(r.out.find("scenario.yaml") != std::string::npos);
  CHECK(!fs::exists(out));
  fs::remove_all(sim);
}

TEST_CASE("an IMU in the stream: run and replay give the bytes of the run without it", "[cli][replay][imu][scenario]") {
  // MonoSLAM takes no IMU events: adding an IMU (streams of its own) changes none of its
  // numbers, summary.json says the IMU's events were not used, and replay of a folder with
  // imu.csv gives the same bytes again.
  const fs::path plain = scratch("imu_plain"), ran = scratch("imu_run"), sim = scratch("imu_sim"), rep = scratch("imu_rep");
  const std::string common = kScenarios + "room_static.yaml --set duration=2 --seed 5";
  const std::string imu = " --set 'sensors=[{imu: {rate_hz: 250, mount: {translation: [0.02, 0, 0]}}}]'";
  REQUIRE(run("run " + common + " --out " + plain.string()).code == 0);
  Result r = run("run " + common + imu + " --out " + ran.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("sensor        imu 1: 501 of 501 events not used by monoslam") != std::string::npos);
  REQUIRE(run("simulate " + common + imu + " --out " + sim.string()).code == 0);
  r = run("replay " + sim.string() + " --out " + rep.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* f : {"est_cam.tum", "est_cam_cov.txt", "metrics.csv"}) {
    INFO(f);
    CHECK(readText(plain / f) == readText(ran / f));
    CHECK(readText(ran / f) == readText(rep / f));
  }
  const std::string summary = readText(rep / "summary.json");
  CHECK(summary.find("\"events\": 501,\n      \"id\": 1,\n      \"kind\": \"imu\",\n      \"used\": 0") != std::string::npos);
  // 2 s at 250 Hz: samples 0, 1/250, ..., 2 s.
  std::ifstream imu_csv(sim / "imu.csv");
  long lines = 0;
  for (std::string line; std::getline(imu_csv, line);) ++lines;
  CHECK(lines == 1 + 501);

  // A malformed sample is named by file and line, exit 2, nothing written.
  const fs::path bad = scratch("imu_bad");
  std::string text = readText(sim / "imu.csv");
  const std::size_t third = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);  // end of line 3
  text.insert(third, "x");
  std::ofstream(sim / "imu.csv", std::ios::binary | std::ios::trunc) << text;
  r = run("replay " + sim.string() + " --out " + bad.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("imu.csv:3: column gz: expected a number") != std::string::npos);
  CHECK(!fs::exists(bad));
  for (const fs::path& p : {plain, ran, sim, rep}) fs::remove_all(p);
}

TEST_CASE("stereo frames and body velocities in the stream: run and replay agree, files named on errors",
          "[cli][replay][stereo][imu][scenario]") {
  // A stereo pair and a velocity-output IMU add events MonoSLAM does not take: its numbers stay
  // those of the plain run, and the folder's stereo_measurements.csv and velocity.csv replay
  // to the same bytes and the same event counts.
  const fs::path plain = scratch("st_plain"), ran = scratch("st_run"), sim = scratch("st_sim"), rep = scratch("st_rep");
  const std::string common = kScenarios + "room_static.yaml --set duration=1 --seed 3";
  const std::string extra = " --set 'sensor.stereo={baseline: 0.25}' --set 'sensors=[{imu: {output: velocity, rate_hz: 20}}]'";
  REQUIRE(run("run " + common + " --out " + plain.string()).code == 0);
  Result r = run("run " + common + extra + " --out " + ran.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("sensor        body_velocity 1: 21 of 21 events not used by monoslam") != std::string::npos);
  CHECK(r.out.find("sensor        stereo 0: 31 of 31 events not used by monoslam") != std::string::npos);
  REQUIRE(run("simulate " + common + extra + " --out " + sim.string()).code == 0);
  CHECK(fs::exists(sim / "stereo_measurements.csv"));
  CHECK(fs::exists(sim / "velocity.csv"));
  CHECK_FALSE(fs::exists(sim / "imu.csv"));
  r = run("replay " + sim.string() + " --out " + rep.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("sensor        stereo 0: 31 of 31 events not used by monoslam") != std::string::npos);
  for (const char* f : {"est_cam.tum", "est_cam_cov.txt", "metrics.csv"}) {
    INFO(f);
    CHECK(readText(plain / f) == readText(ran / f));
    CHECK(readText(ran / f) == readText(rep / f));
  }
  // A stereo row of a frame that is not one is named by file and line.
  std::ofstream(sim / "stereo_measurements.csv", std::ios::app) << "999,33.3,5,1,2,3,4,1\n";
  const fs::path bad = scratch("st_bad");
  r = run("replay " + sim.string() + " --out " + bad.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("stereo_measurements.csv:") != std::string::npos);
  CHECK(r.out.find("frame 999 is not a frame") != std::string::npos);
  CHECK(!fs::exists(bad));
  for (const fs::path& p : {plain, ran, sim, rep}) fs::remove_all(p);
}
