// `simulate` end to end in the library: determinism to the byte, atomic output, summary
// consistent with the files, every shipped scenario runs.
#include <unistd.h>

#include <catch2/catch.hpp>
#include "tests/support/files.hpp"
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulate_output.hpp"
#include "sim/planar/planar_run.hpp"
#include "sim/simulation.hpp"

namespace fs = std::filesystem;

namespace {

using slambot_test::slurp;

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

sim::Scenario load(const std::string& file, std::vector<std::string> overrides = {}) {
  sim::LoadResult r = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(r.ok());
  return *r.scenario;
}

const char* kFiles[] = {"truth_cam.tum",   "truth_cam_rates.csv",   "truth_points.csv", "truth_objects.csv",
                        "measurements.csv", "measurement_truth.csv", "summary.json"};

}  // namespace

TEST_CASE("same scenario and seed give identical bytes, another seed gives other measurements", "[simulate][scenario]") {
  const sim::Scenario s = load("bounce.yaml", {"duration=2"});
  const fs::path a = scratch("det_a"), b = scratch("det_b"), c = scratch("det_c");
  sim::SimulateOptions o;
  o.out_dir = a.string();
  sim::simulateToDirectory(s, o);
  o.out_dir = b.string();
  sim::simulateToDirectory(s, o);
  sim::Scenario s2 = s;
  s2.seed = s.seed + 1;
  o.out_dir = c.string();
  sim::simulateToDirectory(s2, o);
  for (const char* f : kFiles) {
    INFO(f);
    CHECK(slurp(a / f) == slurp(b / f));
  }
  CHECK(slurp(a / "measurements.csv") != slurp(c / "measurements.csv"));
  CHECK(slurp(a / "truth_objects.csv") == slurp(c / "truth_objects.csv"));  // bounce draws no random numbers
  for (const auto& p : {a, b, c}) fs::remove_all(p);
}

TEST_CASE("summary.json agrees with the files it describes", "[simulate][scenario]") {
  const sim::Scenario s = load("room_walkers.yaml", {"duration=1", "sensor.outlier_rate=0.05", "sensor.dropout=0.1"});
  const fs::path out = scratch("summary");
  sim::SimulateOptions o;
  o.out_dir = out.string();
  const nlohmann::json j = sim::simulateToDirectory(s, o);
  CHECK(nlohmann::json::parse(slurp(out / "summary.json")) == j);
  CHECK(j["frames"] == 31);
  CHECK(j["scenario_hash"] == sim::scenarioHash(s));
  CHECK(j["static_points"] == 370);  // 240 + 40 + 80 generated, 10 target points
  CHECK(j["moving_points"] == 90);

  std::ifstream meas(out / "measurements.csv"), mt(out / "measurement_truth.csv");
  std::string line, tline;
  std::getline(meas, line);
  CHECK(line == "frame,t,id,u,v,sigma");
  std::getline(mt, tline);
  long n = 0, moving = 0, outliers = 0;
  while (std::getline(meas, line)) {
    REQUIRE(std::getline(mt, tline));
    ++n;
    std::vector<std::string> f;
    std::stringstream ss(tline);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    REQUIRE(f.size() == 8);
    moving += f[3] == "1";
    outliers += f[4] == "1";
    // Same frame and id on both lines.
    CHECK(line.substr(0, line.find(',')) == f[0]);
  }
  CHECK(n == j["measurements"]["total"].get<long>());
  CHECK(moving == j["measurements"]["moving"].get<long>());
  CHECK(outliers == j["measurements"]["outliers"].get<long>());
  CHECK(outliers > 0);
  CHECK(j["not_measured"]["dropped"].get<long>() > 0);
  CHECK(moving > 0);

  // TUM file: one pose per frame with unit quaternions, first pose = the trajectory's.
  std::ifstream tum(out / "truth_cam.tum");
  std::getline(tum, line);
  CHECK(line[0] == '#');
  int poses = 0;
  double t, x, y, z, qx, qy, qz, qw;
  while (tum >> t >> x >> y >> z >> qx >> qy >> qz >> qw) {
    CHECK(std::abs(qx * qx + qy * qy + qz * qz + qw * qw - 1.0) < 1e-9);
    if (poses == 0) {
      CHECK(x == Approx(-2.5).margin(0.01));  // first waypoint, within the hand-shake
      CHECK(y == Approx(-1.5).margin(0.01));
    }
    ++poses;
  }
  CHECK(poses == 31);
  fs::remove_all(out);
}

TEST_CASE("output appears complete or not at all", "[simulate][unit]") {
  const sim::Scenario s = load("handshake.yaml", {"duration=0.5"});
  const fs::path out = scratch("atomic");
  fs::create_directories(out);
  std::ofstream(out / "keep.txt") << "old";
  sim::SimulateOptions o;
  o.out_dir = out.string();
  CHECK_THROWS_AS(sim::simulateToDirectory(s, o), sim::OutputError);
  CHECK(fs::exists(out / "keep.txt"));
  CHECK_FALSE(fs::exists(out / "summary.json"));
  // Overwriting is refused too: the folder is not slambot's (no marker), so nothing in it goes.
  o.overwrite = true;
  CHECK_THROWS_AS(sim::simulateToDirectory(s, o), sim::OutputError);
  CHECK(fs::exists(out / "keep.txt"));
  fs::remove(out / "keep.txt");
  sim::simulateToDirectory(s, o);  // an empty folder may be replaced
  for (const char* f : kFiles) CHECK(fs::exists(out / f));
  sim::simulateToDirectory(s, o);  // and slambot's own output
  for (const char* f : kFiles) CHECK(fs::exists(out / f));
  // No staging folders are left beside the output.
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    CHECK(e.path().filename().string().find(out.filename().string() + ".partial") == std::string::npos);
  // A failure part-way (unwritable target parent) leaves nothing behind.
  o.out_dir = "/proc/slambot_cannot_write_here/out";
  CHECK_THROWS_AS(sim::simulateToDirectory(s, o), sim::OutputError);
  fs::remove_all(out);
}

TEST_CASE("every shipped scenario loads, says what it is for, and simulates", "[simulate][scenario]") {
  int count = 0;
  for (const auto& e : fs::directory_iterator(fs::path(SLAMBOT_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    INFO(e.path());
    const std::string text = slurp(e.path());
    CHECK(text.rfind("# ", 0) == 0);  // opens with a comment on what it is for
    const sim::Scenario s = load(e.path().filename().string(), {"duration=1"});
    if (s.planar) {
      // A planar robot's scenario: range-bearing scans, no camera (tests/sim/test_planar_scenario.cpp).
      sim::PlanarRun planar(s, 0);
      long returns = 0;
      while (!planar.done())
        for (const slam::SensorEvent& ev : planar.next())
          if (const auto* scan = std::get_if<slam::RangeBearingScan>(&ev.data)) returns += static_cast<long>(scan->returns.size());
      CHECK(returns >= planar.frameCount());  // at least a return a scan on average
      continue;
    }
    sim::Simulation run(s, 0);
    long measured = 0;
    while (!run.done()) measured += static_cast<long>(run.step().measurements.features.size());
    CHECK(measured > 30 * 20);  // at least 20 features a frame on average
  }
  CHECK(count >= 4);
}

TEST_CASE("the straight scenario's camera moves at constant velocity with no jitter", "[simulate][scenario]") {
  const sim::Scenario s = load("straight.yaml", {"duration=2"});
  sim::Simulation run(s, 0);
  while (!run.done()) {
    const sim::SimFrame& f = run.step();
    CHECK(f.camera.v_w.x() == Approx(0.5).margin(1e-12));
    CHECK(f.camera.a_w.norm() < 1e-12);
    CHECK(f.camera.omega_c.norm() < 1e-12);
    CHECK(f.camera.T_wc.t.x() == Approx(-6.0 + 0.5 * f.t).margin(1e-12));
  }
}

TEST_CASE("a camera riding a Box2D body moves with it", "[simulate][scenario]") {
  const std::string yaml = R"(
duration: 3
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  trajectory: {type: body, body: cart, mount_offset: [0.2, 0.0, 1.2], mount_pitch_deg: -10}
world:
  walls:
    - {from: [6, -3], to: [6, 3]}
  points:
    - {type: walls, count: 100}
  objects:
    - {name: cart, shape: box, size: [0.6, 0.4], height: 0.5, position: [0, 0], yaw_deg: 30, features: 5,
       behaviour: {type: constant_velocity, velocity: [0.5, 0.2]}}
)";
  sim::LoadResult r = sim::loadScenarioText(yaml, "body.yaml");
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  sim::Simulation run(*r.scenario, 0);
  int seen = 0;
  while (!run.done()) {
    const sim::SimFrame& f = run.step();
    const sim::ObjectState& cart = f.objects[0];
    const Eigen::Vector3d expected =
        cart.pose().R * Eigen::Vector3d(0.2, 0.0, 1.2) + Eigen::Vector3d(cart.p_w.x(), cart.p_w.y(), 0.0);
    CHECK((f.camera.T_wc.t - expected).norm() < 1e-12);
    CHECK((f.camera.v_w.head<2>() - cart.v_w).norm() < 1e-9);
    // The camera looks along the cart's heading, 10 degrees down.
    const Eigen::Vector3d z_c = f.camera.T_wc.R.col(2);
    CHECK(z_c.z() == Approx(-std::sin(10 * M_PI / 180)).margin(1e-9));
    CHECK(std::atan2(z_c.y(), z_c.x()) == Approx(30 * M_PI / 180).margin(1e-6));
    seen += static_cast<int>(f.measurements.features.size());
  }
  CHECK(seen > 0);
}

TEST_CASE("a failed write names the file and the system's reason", "[simulate][unit]") {
  // Before: "write failed" alone (a full disk looked like any other failure).
  sim::TextFile f("/dev/full");
  for (int i = 0; i < 10000; ++i) f.printf("%d,%.17g\n", i, 1.0 / (i + 1));
  try {
    f.close();
    FAIL("close() of /dev/full did not fail");
  } catch (const sim::OutputError& e) {
    const std::string what = e.what();
    CHECK(what.find("/dev/full") != std::string::npos);
    CHECK(what.find("No space left on device") != std::string::npos);
  }
}
