// `slambot export` as a user meets it: what it prints (the frames, the notes of what the
// format cannot hold), and bad arguments refused with exit 2 and nothing written.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/command.hpp"

namespace fs = std::filesystem;
using slambot_test::runSlambot;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_export_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

const std::string kScenarios = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/";

}  // namespace

TEST_CASE("export prints the frames and what the format cannot hold, and export.json names the frames", "[cli][export]") {
  const fs::path out = scratch("kitti");
  const auto r = runSlambot("export " + kScenarios + "vislam_room.yaml --format kitti --frames 0:2 --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("exported      kitti: frames 0 to 1 (2), stereo") != std::string::npos);
  CHECK(r.out.find("KITTI odometry has no IMU") != std::string::npos);
  std::ifstream in(out / "export.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["format"] == "kitti");
  CHECK(j["frames"]["count"] == 2);
  CHECK(j["stereo"]["baseline_m"].get<double>() == 0.12);
  CHECK(j["notes"].size() == 2);
  CHECK(fs::exists(out / "slambot/truth_cam.tum"));
  fs::remove_all(out);
}

TEST_CASE("export refuses an unknown format, a bad frame range, a bad sequence and a planar scenario with exit 2, writing nothing",
          "[cli][export]") {
  const fs::path out = scratch("bad");
  const std::string base = "export " + kScenarios + "room_static.yaml --out " + out.string();
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {Case{" --format euro", "--format 'euro': expected euroc, tum-rgbd or kitti"},
                        Case{" --format euroc --frames 5:3", "--frames '5:3': need 0 <= A < B"},
                        Case{" --format kitti --sequence 123", "--sequence '123': expected two digits"},
                        Case{" --format tum-rgbd --set camera.frame_rate=-1", "frame_rate"}}) {
    INFO(c.args);
    const auto r = runSlambot(base + c.args);
    CHECK(r.code == 2);
    CHECK(r.out.find(c.message) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  const auto r = runSlambot("export " + kScenarios + "huang_circles.yaml --format kitti --out " + out.string());
  CHECK(r.code == 2);
  CHECK(r.out.find("scenario 'huang_circles' is a planar robot scenario (robot:): it has no camera") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}
