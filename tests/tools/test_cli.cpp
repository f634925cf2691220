// The slambot command line as a user meets it: exit codes, messages pointing at the
// mistake, and no output written on bad input.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include "sim/scoring/image_tracking.hpp"
#include "tests/support/command.hpp"
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using Result = slambot_test::CommandResult;
Result run(const std::string& args) { return slambot_test::runSlambot(args); }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

const std::string kScenarios = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/";

}  // namespace

TEST_CASE("validate accepts every shipped scenario", "[cli][scenario]") {
  // Every file in scenarios/, so that a new one, or a new check, cannot leave one behind.
  int count = 0;
  for (const auto& e : fs::directory_iterator(kScenarios)) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    const Result r = run("validate " + e.path().string());
    INFO(e.path().string() << "\n" << r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find(": ok") != std::string::npos);
  }
  CHECK(count >= 10);
}

TEST_CASE("validate and run refuse a known target out of view and an object inside a wall, exit 2", "[cli][scenario]") {
  const fs::path dir = scratch("geometry");
  fs::create_directories(dir);
  // A static camera at (0, 0, 1.5) looking along +x; the second target point is far left of
  // the image (u = 319.5 - 500 * 2.5 / 3 = -97.2), the cart stands across the wall y = 1.
  const std::string head =
      "# probe\n"
      "duration: 1\n"
      "camera:\n"
      "  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}\n"
      "  trajectory: {type: static, position: [0, 0, 1.5]}\n"
      "world:\n"
      "  points:\n"
      "    - {type: volume, count: 100, min: [2, -2, 0], max: [6, 2, 2]}\n";
  const fs::path target = dir / "target.yaml";
  std::ofstream(target) << head
                        << "  target:\n"
                           "    points:\n"
                           "      - [3, 0, 1]\n"
                           "      - [3, 2.5, 1.5]\n";
  const fs::path wall = dir / "wall.yaml";
  std::ofstream(wall) << head
                      << "  walls:\n"
                         "    - {name: side, from: [-5, 1], to: [5, 1]}\n"
                         "  objects:\n"
                         "    - name: cart\n"
                         "      shape: box\n"
                         "      size: [0.8, 0.5]\n"
                         "      position: [2, 0.9]\n"
                         "      behaviour: {type: constant_velocity, velocity: [0.2, 0]}\n";
  Result r = run("validate " + target.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find(target.string() +
                   ":12:9: error: world.target.points[1]: projects to pixel (-97.1667, 239.5) at t = 0, outside the "
                   "640 x 480 image") != std::string::npos);
  CHECK(r.out.find("a known target must be in view of the camera at the start") != std::string::npos);
  r = run("validate " + wall.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find(wall.string() + ":12:7: error: world.objects[0]: starts inside wall 0 ('side')") != std::string::npos);
  // Every verb that loads a scenario refuses it the same way, and writes nothing.
  for (const fs::path& f : {target, wall}) {
    const fs::path out = dir / "out";
    for (const std::string& verb : {"simulate", "run", "mc"}) {
      r = run(verb + " " + f.string() + " --out " + out.string() + (verb == "mc" ? " --runs 2" : ""));
      INFO(verb << " " << f << "\n" << r.out);
      CHECK(r.code == 2);
      CHECK(r.out.find(f.string() + ":12:") != std::string::npos);
      CHECK_FALSE(fs::exists(out));
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("a typo gets file:line:column, the key path and a suggestion, exit 2, nothing written", "[cli][scenario]") {
  const fs::path dir = scratch("typo");
  fs::create_directories(dir);
  const fs::path file = dir / "typo.yaml";
  {
    std::ifstream in(kScenarios + "handshake.yaml");
    std::ofstream out(file);
    std::string line;
    while (std::getline(in, line)) {
      const auto at = line.find("translation_mm");
      if (at != std::string::npos) line.replace(at, 14, "translaton_mm");
      out << line << "\n";
    }
  }
  // The typo'd key is on the line of "translation_mm" in the original.
  int expected_line = 0;
  {
    std::ifstream in(file);
    std::string line;
    for (int n = 1; std::getline(in, line); ++n)
      if (line.find("translaton_mm") != std::string::npos) expected_line = n;
  }
  REQUIRE(expected_line > 0);
  Result r = run("validate " + file.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find(file.string() + ":" + std::to_string(expected_line) + ":5:") != std::string::npos);
  CHECK(r.out.find("camera.jitter.translaton_mm") != std::string::npos);
  CHECK(r.out.find("did you mean 'translation_mm'") != std::string::npos);

  const fs::path out = dir / "out";
  r = run("simulate " + file.string() + " --out " + out.string());
  CHECK(r.code == 2);
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST_CASE("simulate writes its files, refuses to overwrite without --force, --seed changes the run", "[cli][scenario]") {
  const fs::path out = scratch("sim");
  Result r = run("simulate " + kScenarios + "handshake.yaml --out " + out.string() + " --set duration=1");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("measurements") != std::string::npos);
  CHECK(fs::exists(out / "summary.json"));
  r = run("simulate " + kScenarios + "handshake.yaml --out " + out.string() + " --set duration=1");
  CHECK(r.code == 2);  // an existing --out is a bad argument, as for mc
  CHECK(r.out.find("exists") != std::string::npos);
  r = run("simulate " + kScenarios + "handshake.yaml --out " + out.string() + " --set duration=1 --seed 99 --force");
  CHECK(r.code == 0);
  std::ifstream s(out / "summary.json");
  std::string all((std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  CHECK(all.find("\"seed\": 99") != std::string::npos);
  fs::remove_all(out);
}

TEST_CASE("monoslambot runs write classification.csv and the batch pools it", "[cli][scenario]") {
  const fs::path out = scratch("classify");
  Result r = run("mc " + kScenarios + "blind_spot.yaml --runs 2 --jobs 2 --out " + out.string() + " --set duration=4");
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* run_dir : {"run_0000", "run_0001"}) {
    std::ifstream c(out / "runs" / run_dir / "classification.csv");
    std::string header;
    REQUIRE(std::getline(c, header));
    CHECK(header.rfind("id,attempt,object,truth,truth_speed,", 0) == 0);
    std::string row;
    CHECK(std::getline(c, row));  // at least one classification
  }
  std::ifstream s(out / "mc_summary.json");
  std::string all((std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  CHECK(all.find("\"classification\"") != std::string::npos);
  CHECK(all.find("\"false_alarm\"") != std::string::npos);
  // A classifier section with estimator type bot is an error naming the key.
  r = run("validate " + kScenarios + "handshake.yaml --set estimator.classifier={alpha: 0.01}");
  CHECK(r.code == 2);
  CHECK(r.out.find("estimator.classifier") != std::string::npos);
  fs::remove_all(out);
}

TEST_CASE("image-mode runs write the front end's measurements and tracks and the batch pools them", "[cli][scenario][image]") {
  const fs::path out = scratch("image");
  Result r = run("mc " + kScenarios + "room_static.yaml --runs 2 --jobs 2 --out " + out.string() +
                 " --set duration=1 --set sensor.type=image");
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* run_dir : {"run_0000", "run_0001"}) {
    const std::vector<sim::ImageMeasurementRecord> m =
        sim::readImageMeasurementsCsv((out / "runs" / run_dir / "image_measurements.csv").string());
    const std::vector<sim::ImageTrackRecord> t =
        sim::readImageTracksCsv((out / "runs" / run_dir / "image_tracks.csv").string());
    CHECK(m.size() > 500);
    CHECK(t.size() > 20);
  }
  std::ifstream s(out / "mc_summary.json");
  std::string all((std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  CHECK(all.find("\"image\"") != std::string::npos);
  CHECK(all.find("\"mismatch\"") != std::string::npos);
  // A single run prints the front end's figures.
  const fs::path one = scratch("image_run");
  r = run("run " + kScenarios + "room_static.yaml --out " + one.string() + " --set duration=1 --set sensor.type=image");
  CHECK(r.code == 0);
  CHECK(r.out.find("front end") != std::string::npos);
  CHECK(fs::exists(one / "image_measurements.csv"));
  fs::remove_all(out);
  fs::remove_all(one);
}

TEST_CASE("bad arguments exit 2 with a message", "[cli][unit]") {
  CHECK(run("").code == 2);
  CHECK(run("simulate").code == 2);
  CHECK(run("frobnicate").code == 2);
  const Result r = run("validate /nonexistent/file.yaml");
  CHECK(r.code == 2);
  CHECK(r.out.find("/nonexistent/file.yaml") != std::string::npos);
  CHECK(run("--version").code == 0);
}

TEST_CASE("every command reports a failure in one form, 'slambot <verb>: <what>', with its exit code", "[cli][unit]") {
  // A user's own folder given as --out with --force: refused before anything is computed.
  const fs::path mine = scratch("mine");
  fs::create_directories(mine);
  { std::ofstream(mine / "thesis.tex") << "\\documentclass{article}\n"; }
  const fs::path tum = scratch("tum");
  fs::create_directories(tum);
  { std::ofstream(tum / "a.tum") << "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n"; }
  const std::string a_tum = (tum / "a.tum").string();
  const std::string into_mine = " --force --out " + mine.string();
  struct Case {
    std::string verb, args;
    int code;
  };
  const std::vector<Case> cases = {
      // Failures while writing: exit 1.
      {"eval", "eval --ref " + a_tum + " --est " + a_tum + " --json /nonexistent/folder/ape.json", 1},
      // Requests that cannot be done as asked: exit 2 (refusing to replace a user's folder is
      // one, for every command alike; it was exit 1 for all but mc).
      {"simulate", "simulate " + kScenarios + "handshake.yaml --set duration=0.5" + into_mine, 2},
      {"run", "run " + kScenarios + "handshake.yaml --set duration=0.5" + into_mine, 2},
      {"observe", "observe " + kScenarios + "handshake.yaml --set duration=0.5 --no-plot" + into_mine, 2},
      {"render", "render " + kScenarios + "room_static.yaml --frames 0:1" + into_mine, 2},
      {"mc", "mc " + kScenarios + "handshake.yaml --runs 1 --set duration=0.5" + into_mine, 2},
      {"mc", "mc " + kScenarios + "handshake.yaml --runs 1 --sweep seed=1,2" + into_mine, 2},
      {"mc", "mc " + kScenarios + "handshake.yaml --runs 1 --shard 2/2 --out " + mine.string() + "_shard", 2},
      {"mc", "mc " + kScenarios + "handshake.yaml --runs 1 --no-plot --out " + mine.string() + "_np", 2},
      {"merge", "merge /nonexistent/batch --out " + mine.string() + "_merged", 2},
      {"render", "render " + kScenarios + "room_static.yaml --frames 5:2 --out " + mine.string() + "_r", 2},
      {"eval", "eval --ref " + a_tum + " --est " + a_tum + " --delta 0", 2},
      {"segment", "segment " + a_tum + into_mine, 2},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    INFO(c.args << "\n" << r.out);
    CHECK(r.code == c.code);
    CHECK(r.out.find("slambot " + c.verb + ": ") != std::string::npos);
    CHECK(r.out.find("terminate called") == std::string::npos);
  }
  CHECK(fs::exists(mine / "thesis.tex"));
  for (const char* suffix : {"_shard", "_np", "_merged", "_r"}) CHECK_FALSE(fs::exists(mine.string() + suffix));
  fs::remove_all(mine);
  fs::remove_all(tum);
}

TEST_CASE("every test name survives ctest: no semicolon, no leading dashes", "[cli][unit]") {
  // catch_discover_tests hands each name to CMake, which splits a list at ';': the two halves
  // match no test, Catch runs nothing and exits 0, and ctest reports the test as passed. Eleven
  // tests were skipped that way before this check (issue 17). A leading "--" is read as an
  // option. (Catch's spec characters ',', '[' and ']' are escaped by catch_discover_tests.)
  char self[4096] = {};
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  REQUIRE(n > 0);
  // (Catch2 v2 exits with the number of names listed, so the exit code says nothing here.)
  const Result r = slambot_test::runShell("'" + std::string(self) + "' --list-test-names-only");
  std::istringstream names(r.out);
  std::string name;
  int count = 0;
  while (std::getline(names, name)) {
    if (name.empty()) continue;
    ++count;
    INFO(name);
    CHECK(name.find(';') == std::string::npos);
    CHECK(name.rfind("--", 0) != 0);
  }
  CHECK(count > 100);
}
