// Tests of the scenario loader: values and unit conversion of a full file, and for each
// kind of mistake the message, its line:column and its key path; overrides; the hash.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "sim/estimator_factory.hpp"
#include "sim/scenario_loader.hpp"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// 1-based line and column of the first occurrence of `needle` in `text` (an independent
/// oracle for the loader's marks).
std::pair<int, int> posOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < at; ++i)
    if (text[i] == '\n') ++line, line_start = i + 1;
  return {line, static_cast<int>(at - line_start) + 1};
}

std::string allErrors(const sim::LoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += sim::formatDiagnostic(e) + "\n";
  return s;
}

/// The one error of a load that must fail with exactly one error.
sim::Diagnostic onlyError(const sim::LoadResult& r) {
  INFO(allErrors(r));
  REQUIRE_FALSE(r.ok());
  REQUIRE_FALSE(r.scenario.has_value());
  REQUIRE(r.errors.size() == 1);
  return r.errors[0];
}

/// The diagnostic points at `offset` characters after the first `needle` in `text`.
void checkAt(const sim::Diagnostic& d, const std::string& text, const std::string& needle, int offset = 0) {
  INFO(sim::formatDiagnostic(d));
  const auto [line, column] = posOf(text, needle);
  CHECK(d.line == line);
  CHECK(d.column == column + offset);
}

const std::string kIntrinsics = "  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}\n";

/// A small valid scenario; tests append to or edit it.
const std::string kMinimal = "duration: 2\n"
                             "camera:\n" + kIntrinsics +
                             "  trajectory:\n"
                             "    type: static\n"
                             "    position: [0, 0, 1.5]\n"
                             "world:\n"
                             "  points:\n"
                             "    - type: volume\n"
                             "      count: 100\n"
                             "      min: [2, -2, 0]\n"
                             "      max: [6, 2, 2]\n";

}  // namespace

TEST_CASE("a full scenario file loads with SI values", "[scenario][unit]") {
  const std::string path = std::string(SLAMBOT_SOURCE_DIR) + "/tests/data/scenarios/full_valid.yaml";
  const sim::LoadResult r = sim::loadScenarioFile(path);
  INFO(allErrors(r));
  REQUIRE(r.ok());
  const sim::Scenario& s = *r.scenario;
  CHECK(s.name == "full_valid_example");
  CHECK(s.description.rfind("A camera walking", 0) == 0);
  CHECK(s.duration == 12.5);
  CHECK(s.seed == 42u);
  CHECK(s.source_path == path);
  CHECK(s.frameCount() == 251);  // 12.5 s * 20 Hz + 1

  const auto& cam = s.camera;
  CHECK(cam.intrinsics.fx == 520);
  CHECK(cam.intrinsics.fy == 510);
  CHECK(cam.intrinsics.cx == 320);
  CHECK(cam.intrinsics.cy == 240);
  CHECK(cam.intrinsics.width == 640);
  CHECK(cam.intrinsics.height == 480);
  CHECK(cam.frame_rate == 20);
  REQUIRE(cam.trajectory.type == sim::TrajectoryConfig::Type::Waypoints);
  REQUIRE(cam.trajectory.waypoints.size() == 3);
  const auto& w1 = cam.trajectory.waypoints[1];
  CHECK(w1.t == 6);
  CHECK(w1.position == Eigen::Vector3d(3, 1, 1.6));
  CHECK(w1.yaw == Approx(M_PI / 2));
  CHECK(w1.roll == Approx(5 * kDeg));
  CHECK(w1.pitch == 0);
  CHECK(cam.trajectory.waypoints[0].pitch == Approx(-10 * kDeg));
  CHECK(cam.jitter.translation_rms == Approx(1.5e-3));
  CHECK(cam.jitter.rotation_rms == Approx(0.2 * kDeg));
  CHECK(cam.jitter.band_low == 1);
  CHECK(cam.jitter.band_high == 8);
  CHECK(cam.jitter.components == 32);

  const auto& w = s.world;
  REQUIRE(w.points.size() == 5);
  CHECK(w.points[0].where == sim::PointSetConfig::Where::Explicit);
  REQUIRE(w.points[0].points.size() == 2);
  CHECK(w.points[0].points[1] == Eigen::Vector3d(4, 5, 6));
  CHECK(w.points[1].where == sim::PointSetConfig::Where::Walls);
  CHECK(w.points[1].count == 200);
  CHECK(w.points[2].where == sim::PointSetConfig::Where::Obstacles);
  CHECK(w.points[3].where == sim::PointSetConfig::Where::Ground);
  CHECK(w.points[3].min == Eigen::Vector3d(-5, -5, 0));
  CHECK(w.points[3].max == Eigen::Vector3d(5, 5, 0));
  CHECK(w.points[4].where == sim::PointSetConfig::Where::Volume);
  CHECK(w.points[4].max == Eigen::Vector3d(1, 1, 2));

  REQUIRE(w.walls.size() == 2);
  CHECK(w.walls[0].name == "north");
  CHECK(w.walls[0].height == 3);
  CHECK(w.walls[0].thickness == 0.2);
  CHECK(w.walls[1].name.empty());
  CHECK(w.walls[1].height == 2.5);
  CHECK(w.walls[1].thickness == 0.1);
  CHECK(w.walls[1].to == Eigen::Vector2d(5, -5));

  REQUIRE(w.obstacles.size() == 2);
  CHECK(w.obstacles[0].footprint.shape == sim::Footprint::Shape::Circle);
  CHECK(w.obstacles[0].footprint.radius == 0.4);
  CHECK(w.obstacles[1].footprint.shape == sim::Footprint::Shape::Box);
  CHECK(w.obstacles[1].footprint.size == Eigen::Vector2d(1, 0.5));
  CHECK(w.obstacles[1].yaw == Approx(30 * kDeg));

  REQUIRE(w.objects.size() == 2);
  const auto& cart = w.objects[0];
  CHECK(cart.name == "cart");
  CHECK(cart.footprint.height == 1.2);
  CHECK(cart.position == Eigen::Vector2d(1, -2));
  CHECK(cart.yaw == Approx(M_PI / 2));
  CHECK(cart.feature_count == 30);
  CHECK_FALSE(cart.fixed_rotation);
  CHECK(cart.density == 20);
  CHECK(cart.behaviour.type == sim::BehaviourConfig::Type::Waypoints);
  REQUIRE(cart.behaviour.waypoints.size() == 3);
  CHECK(cart.behaviour.waypoints[2] == Eigen::Vector2d(4, 2));
  CHECK(cart.behaviour.speed == 0.7);
  CHECK_FALSE(cart.behaviour.loop);
  const auto& walker = w.objects[1];
  CHECK(walker.behaviour.type == sim::BehaviourConfig::Type::RandomWalk);
  CHECK(walker.behaviour.heading_noise == Approx(45 * kDeg));
  CHECK(walker.feature_count == 20);
  CHECK(walker.fixed_rotation);
  CHECK(w.physics.substeps == 4);
  CHECK(w.physics.velocity_iterations == 6);
  CHECK(w.physics.position_iterations == 2);

  CHECK(s.sensor.margin == 4);
  CHECK(s.sensor.min_depth == 0.2);
  CHECK(s.sensor.max_depth == 30);
  CHECK_FALSE(s.sensor.occlusion);
  CHECK(s.sensor.pixel_sigma == 0.5);
  CHECK(s.sensor.dropout == 0.1);
  CHECK(s.sensor.outlier_rate == 0.02);
  CHECK(sim::scenarioHash(s).size() == 16);
}

TEST_CASE("defaults fill what a minimal scenario leaves out", "[scenario][unit]") {
  const sim::LoadResult r = sim::loadScenarioText(kMinimal, "dir/minimal.yaml");
  INFO(allErrors(r));
  REQUIRE(r.ok());
  const sim::Scenario& s = *r.scenario;
  CHECK(s.name == "minimal");  // file stem
  CHECK(s.seed == 1u);
  CHECK(s.camera.frame_rate == 30);
  CHECK(s.frameCount() == 61);
  CHECK(s.camera.jitter.translation_rms == 0);
  CHECK(s.camera.jitter.components == 64);
  CHECK(s.camera.trajectory.start.position == Eigen::Vector3d(0, 0, 1.5));
  CHECK_FALSE(s.camera.trajectory.look_at.has_value());
  CHECK(s.sensor.pixel_sigma == 1.0);
  CHECK(s.world.physics.substeps == 8);
}

TEST_CASE("frameCount counts frame 0 and survives rounding", "[scenario][unit]") {
  sim::Scenario s;
  s.duration = 0.3;
  s.camera.frame_rate = 10;  // 0.3 * 10 = 2.9999999999999996 in doubles
  CHECK(s.frameCount() == 4);
  s.duration = 1.05;
  CHECK(s.frameCount() == 11);
}

TEST_CASE("trajectory types read their own keys", "[scenario][unit]") {
  const std::string base = "duration: 2\ncamera:\n" + kIntrinsics + "  trajectory:\n";
  SECTION("linear with look_at and roll") {
    const auto r = sim::loadScenarioText(base +
                                             "    type: linear\n    position: [0, 0, 1]\n    velocity: [0.5, 0, 0]\n"
                                             "    look_at: [5, 0, 1]\n    roll_deg: 10\nworld: {}\n",
                                         "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.ok());
    const auto& t = r.scenario->camera.trajectory;
    CHECK(t.type == sim::TrajectoryConfig::Type::Linear);
    CHECK(t.velocity == Eigen::Vector3d(0.5, 0, 0));
    REQUIRE(t.look_at.has_value());
    CHECK(*t.look_at == Eigen::Vector3d(5, 0, 1));
    CHECK(t.start.roll == Approx(10 * kDeg));
  }
  SECTION("orbit") {
    const auto r = sim::loadScenarioText(base +
                                             "    type: orbit\n    center: [1, 2, 0.5]\n    radius: 3\n"
                                             "    angular_rate_deg: 18\n    start_angle_deg: -90\nworld: {}\n",
                                         "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.ok());
    const auto& t = r.scenario->camera.trajectory;
    CHECK(t.center == Eigen::Vector3d(1, 2, 0.5));
    CHECK(t.radius == 3);
    CHECK(t.height == 1.5);
    CHECK(t.angular_rate == Approx(18 * kDeg));
    CHECK(t.start_angle == Approx(-M_PI / 2));
  }
  SECTION("body") {
    const auto r = sim::loadScenarioText(base +
                                             "    type: body\n    body: cart\n    mount_pitch_deg: -5\n"
                                             "world:\n  objects:\n    - name: cart\n      position: [0, 0]\n"
                                             "      behaviour: {type: bounce, velocity: [1, 0.5]}\n",
                                         "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.ok());
    const auto& t = r.scenario->camera.trajectory;
    CHECK(t.body == "cart");
    CHECK(t.mount_pitch == Approx(-5 * kDeg));
    CHECK(t.mount_offset == Eigen::Vector3d(0, 0, 1.5));
    CHECK(r.scenario->world.objects[0].behaviour.type == sim::BehaviourConfig::Type::Bounce);
  }
}

TEST_CASE("a misspelt key is reported where it is, with a suggestion", "[scenario][unit]") {
  const std::string path = std::string(SLAMBOT_SOURCE_DIR) + "/tests/data/scenarios/typos.yaml";
  const sim::LoadResult r = sim::loadScenarioFile(path);
  INFO(allErrors(r));
  REQUIRE(r.errors.size() == 2);
  CHECK(sim::formatDiagnostic(r.errors[0]) ==
        path + ":9:5: error: camera.jitter.translation_m: unknown key 'translation_m'; did you mean 'translation_mm'?");
  CHECK(sim::formatDiagnostic(r.errors[1]) ==
        path + ":10:19: error: camera.jitter.rotation_deg: must be >= 0, got -1");
}

TEST_CASE("a key far from every valid key lists the valid keys", "[scenario][unit]") {
  const std::string text = kMinimal + "sensor:\n  colour: red\n";
  const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
  checkAt(d, text, "colour");
  CHECK(d.path == "sensor.colour");
  CHECK(d.message.rfind("unknown key 'colour'; valid keys: type, margin_px, min_depth", 0) == 0);
}

TEST_CASE("a value of the wrong type is reported at the value", "[scenario][unit]") {
  SECTION("a word for a number") {
    std::string text = kMinimal;
    text.replace(text.find("fy: 500"), 7, "fy: abc");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "abc");
    CHECK(d.path == "camera.intrinsics.fy");
    CHECK(d.message == "expected a number, got 'abc'");
  }
  SECTION("a list of the wrong length") {
    std::string text = kMinimal;
    text.replace(text.find("position: [0, 0, 1.5]"), 21, "position: [0, 0]");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "[0, 0]");
    CHECK(d.path == "camera.trajectory.position");
    CHECK(d.message == "expected a list of 3 numbers, got a list of 2 items");
  }
  SECTION("a fractional count") {
    std::string text = kMinimal;
    text.replace(text.find("count: 100"), 10, "count: 2.5");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "2.5");
    CHECK(d.path == "world.points[0].count");
    CHECK(d.message == "expected an integer, got '2.5'");
  }
}

TEST_CASE("values out of range name the range", "[scenario][unit]") {
  SECTION("pixel sigma") {
    const std::string text = kMinimal + "sensor: {pixel_sigma_px: -0.5}\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "-0.5");
    CHECK(d.path == "sensor.pixel_sigma_px");
    CHECK(d.message == "must be >= 0, got -0.5");
  }
  SECTION("dropout") {
    const std::string text = kMinimal + "sensor:\n  dropout: 1.5\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "dropout: 1.5", 9);
    CHECK(d.message == "must be in [0, 1], got 1.5");
  }
  SECTION("depth limits") {
    const std::string text = kMinimal + "sensor:\n  min_depth: 5\n  max_depth: 2\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "max_depth: 2", 11);
    CHECK(d.path == "sensor.max_depth");
    CHECK(d.message == "must be greater than min_depth (5), got 2");
  }
  SECTION("jitter band above Nyquist") {
    std::string t2 = kMinimal;
    t2.insert(t2.find("world:"), "  frame_rate: 20\n  jitter: {translation_mm: 1, band_hz: [1, 12]}\n");
    const auto d = onlyError(sim::loadScenarioText(t2, "t.yaml"));
    checkAt(d, t2, "[1, 12]");
    CHECK(d.path == "camera.jitter.band_hz");
    CHECK(d.message == "must satisfy 0 < low < high < 10 Hz (Nyquist, frame_rate / 2), got [1, 12]");
  }
  SECTION("frame rate") {
    std::string text = kMinimal;
    text.insert(text.find("world:"), "  frame_rate: 0\n");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "frame_rate: 0", 12);
    CHECK(d.path == "camera.frame_rate");
    CHECK(d.message == "must be > 0, got 0");
  }
}

TEST_CASE("waypoint trajectories need increasing times and moderate pitch", "[scenario][unit]") {
  const std::string base = "duration: 2\ncamera:\n" + kIntrinsics + "  trajectory:\n    type: waypoints\n";
  SECTION("times not increasing and pitch too steep") {
    const std::string text = base +
                             "    waypoints:\n"
                             "      - {t: 0, position: [0, 0, 1]}\n"
                             "      - {t: 2, position: [1, 0, 1], pitch_deg: 89.5}\n"
                             "      - {t: 1.5, position: [2, 0, 1]}\n"
                             "world: {}\n";
    const auto r = sim::loadScenarioText(text, "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.errors.size() == 2);
    checkAt(r.errors[0], text, "89.5");
    CHECK(r.errors[0].path == "camera.trajectory.waypoints[1].pitch_deg");
    CHECK(r.errors[0].message == "must be in (-89, 89), got 89.5");
    checkAt(r.errors[1], text, "1.5, position");
    CHECK(r.errors[1].path == "camera.trajectory.waypoints[2].t");
    CHECK(r.errors[1].message == "waypoint times must be strictly increasing; got 1.5 after 2");
  }
  SECTION("a single waypoint") {
    const std::string text = base + "    waypoints: [{t: 0, position: [0, 0, 1]}]\nworld: {}\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "[{t");
    CHECK(d.path == "camera.trajectory.waypoints");
    CHECK(d.message == "expected at least 2 waypoints, got 1");
  }
}

TEST_CASE("a missing required key is reported at the map that lacks it", "[scenario][unit]") {
  SECTION("top level") {
    const std::string text = kMinimal.substr(kMinimal.find("camera:"));
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    CHECK(d.line == 1);
    CHECK(d.column == 1);
    CHECK(d.path == "duration");
    CHECK(d.message == "missing required key 'duration'");
  }
  SECTION("inside a flow map") {
    std::string text = kMinimal;
    text.replace(text.find("fx: 500, "), 9, "");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "{fy");
    CHECK(d.path == "camera.intrinsics.fx");
    CHECK(d.message == "missing required key 'fx'");
  }
  SECTION("a required section") {
    const std::string text = kMinimal.substr(0, kMinimal.find("world:"));
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    CHECK(d.path == "world");
    CHECK(d.line == 1);
  }
}

TEST_CASE("a wrong enumeration value lists the choices", "[scenario][unit]") {
  std::string text = kMinimal;
  text.replace(text.find("type: static"), 12, "type: orbitt");
  const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
  checkAt(d, text, "orbitt");
  CHECK(d.path == "camera.trajectory.type");
  CHECK(d.message == "expected one of static, linear, orbit, waypoints, body; got 'orbitt'; did you mean 'orbit'?");
}

TEST_CASE("a key of another variant is reported as not used by this one", "[scenario][unit]") {
  SECTION("trajectory") {
    std::string text = kMinimal;
    text.replace(text.find("type: static"), 12, "type: linear\n    velocity: [1, 0, 0]\n    radius: 2");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "radius");
    CHECK(d.path == "camera.trajectory.radius");
    CHECK(d.message == "key 'radius' is not used by trajectory type 'linear'");
  }
  SECTION("footprint") {
    const std::string text = kMinimal + "  obstacles:\n    - {shape: box, radius: 1, position: [3, 3]}\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "radius: 1");
    CHECK(d.path == "world.obstacles[0].radius");
    CHECK(d.message == "key 'radius' is not used by shape 'box'");
  }
  SECTION("look_at with yaw") {
    std::string text = kMinimal;
    text.insert(text.find("world:"), "    look_at: [5, 0, 1]\n    yaw_deg: 10\n");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "yaw_deg");
    CHECK(d.path == "camera.trajectory.yaw_deg");
  }
}

TEST_CASE("names and cross references are checked", "[scenario][unit]") {
  const std::string objects = "  objects:\n"
                              "    - name: cart\n"
                              "      position: [0, 0]\n"
                              "      behaviour: {type: constant_velocity, velocity: [1, 0]}\n"
                              "    - name: cart\n"
                              "      position: [1, 1]\n"
                              "      behaviour: {type: constant_velocity, velocity: [0, 1]}\n";
  SECTION("duplicate object name") {
    const std::string text = kMinimal + objects;
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    const auto [line, column] = posOf(text, "name: cart\n      position: [1, 1]");
    CHECK(d.line == line);
    CHECK(d.column == column + 6);
    CHECK(d.path == "world.objects[1].name");
    CHECK(d.message == "duplicate object name 'cart' (first given at line " + std::to_string(posOf(text, "cart").first) + ")");
  }
  SECTION("trajectory body that names no object") {
    std::string text = kMinimal + objects.substr(0, objects.find("    - name: cart", 20));
    text.replace(text.find("type: static"), 12, "type: body\n    body: carr");
    text.erase(text.find("    position: [0, 0, 1.5]\n"), 26);
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "carr");
    CHECK(d.path == "camera.trajectory.body");
    CHECK(d.message == "'carr' does not name an object in world.objects; did you mean 'cart'?");
  }
  SECTION("points on walls without walls") {
    const std::string text = kMinimal + "    - {type: walls, count: 10}\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "walls, count");
    CHECK(d.path == "world.points[1].type");
    CHECK(d.message == "points of type 'walls' need at least one wall in world.walls");
  }
}

TEST_CASE("a YAML syntax error gives one diagnostic with its mark", "[scenario][unit]") {
  const std::string text = "duration: 2\n  camera: 3\n";
  const auto d = onlyError(sim::loadScenarioText(text, "bad.yaml"));
  CHECK(d.file == "bad.yaml");
  CHECK(d.line == 2);
  CHECK(d.column == 9);  // the ':' of the wrongly indented key
  CHECK(d.message.rfind("YAML syntax error: ", 0) == 0);
}

TEST_CASE("stray tokens that stop yaml-cpp 0.7's parser are errors, not an endless loop", "[scenario][unit][reliability]") {
  // Found by tools/fuzz: YAML::LoadAll of yaml-cpp 0.7 (Debian 12) looped for ever on these,
  // filling the memory (fixed in yaml-cpp 0.8; the loader no longer calls it). Each must come
  // back with one error.
  for (const std::string text : {"[][][],", ",", "duration: 2\n,\n", "[], [1]"}) {
    INFO(text);
    const auto d = onlyError(sim::loadScenarioText(text, "stray.yaml"));
    CHECK(d.file == "stray.yaml");
    CHECK(d.line >= 1);
    const bool named = d.message.rfind("YAML syntax error: ", 0) == 0 ||
                       d.message.rfind("a second YAML document", 0) == 0;
    CHECK(named);
  }
  // A value after a closed flow list is a second document to yaml-cpp, reported where it starts.
  const auto d = onlyError(sim::loadScenarioText("[1, 2] [3]\n", "two.yaml"));
  CHECK(d.column == 8);
}

TEST_CASE("several mistakes are all reported, in file order", "[scenario][unit]") {
  const std::string text = "duration: -1\n"                           // out of range
                           "camera:\n"
                           "  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640}\n"  // no height
                           "  trajectory:\n"
                           "    type: static\n"
                           "    positon: [0, 0, 1.5]\n"                 // typo -> position missing too
                           "world:\n"
                           "  walls:\n"
                           "    - {from: [0, 0], to: [0, 0], height: x}\n"  // zero length, wrong type
                           "sensor: {dropout: 2, outlier_rate: 0.1, outlier_rate: 0.2}\n";  // range, duplicate
  const auto r = sim::loadScenarioText(text, "t.yaml");
  INFO(allErrors(r));
  REQUIRE(r.errors.size() == 8);
  const auto& e = r.errors;
  CHECK(e[0].path == "duration");
  checkAt(e[0], text, "-1");
  CHECK(e[1].path == "camera.intrinsics.height");
  checkAt(e[1], text, "{fx");
  CHECK(e[2].path == "camera.trajectory.position");  // missing: reported at the trajectory map
  checkAt(e[2], text, "type: static");
  CHECK(e[3].path == "camera.trajectory.positon");
  CHECK(e[3].message == "unknown key 'positon'; did you mean 'position'?");
  checkAt(e[3], text, "positon");
  CHECK(e[4].path == "world.walls[0].to");
  CHECK(e[4].message == "wall has zero length (from == to)");
  CHECK(e[5].path == "world.walls[0].height");
  checkAt(e[5], text, "x}");
  CHECK(e[6].path == "sensor.dropout");
  CHECK(e[7].path == "sensor.outlier_rate");
  CHECK(e[7].message == "duplicate key 'outlier_rate' (first given at line 10)");
  checkAt(e[7], text, "outlier_rate: 0.2");
}

TEST_CASE("overrides change values and the hash", "[scenario][unit]") {
  const auto base = sim::loadScenarioText(kMinimal, "t.yaml");
  REQUIRE(base.ok());
  SECTION("a new section from a dotted path") {
    const auto r = sim::loadScenarioText(kMinimal, "t.yaml", {"camera.jitter.translation_mm=2", "seed=7"});
    INFO(allErrors(r));
    REQUIRE(r.ok());
    CHECK(r.scenario->camera.jitter.translation_rms == Approx(2e-3));
    CHECK(r.scenario->seed == 7u);
    CHECK(sim::scenarioHash(*r.scenario) != sim::scenarioHash(*base.scenario));
  }
  SECTION("list items by [n] and by .n, flow values") {
    const auto a = sim::loadScenarioText(kMinimal, "t.yaml", {"world.points[0].count=5", "camera.trajectory.position=[1, 2, 3]"});
    const auto b = sim::loadScenarioText(kMinimal, "t.yaml", {"world.points.0.count=5", "camera.trajectory.position=[1,2,3]"});
    INFO(allErrors(a) + allErrors(b));
    REQUIRE(a.ok());
    REQUIRE(b.ok());
    CHECK(a.scenario->world.points[0].count == 5);
    CHECK(a.scenario->camera.trajectory.start.position == Eigen::Vector3d(1, 2, 3));
    CHECK(sim::scenarioHash(*a.scenario) == sim::scenarioHash(*b.scenario));
    CHECK(sim::scenarioHash(*a.scenario) != sim::scenarioHash(*base.scenario));
  }
  SECTION("an override with the file's own value keeps the hash") {
    const auto r = sim::loadScenarioText(kMinimal, "t.yaml", {"duration=2"});
    REQUIRE(r.ok());
    CHECK(sim::scenarioHash(*r.scenario) == sim::scenarioHash(*base.scenario));
  }
}

TEST_CASE("bad overrides are reported as overrides", "[scenario][unit]") {
  SECTION("unknown key") {
    const auto d = onlyError(sim::loadScenarioText(kMinimal, "t.yaml", {"duration=3", "camera.jitter.translation_m=2"}));
    CHECK(d.file == "<override 2>");
    CHECK(d.path == "camera.jitter.translation_m");
    CHECK(d.message == "unknown key 'translation_m'; did you mean 'translation_mm'?");
  }
  SECTION("value out of range, at the value's column") {
    const auto d = onlyError(sim::loadScenarioText(kMinimal, "t.yaml", {"camera.frame_rate=-1"}));
    CHECK(sim::formatDiagnostic(d) == "<override 1>:1:19: error: camera.frame_rate: must be > 0, got -1");
  }
  SECTION("index out of range") {
    const auto d = onlyError(sim::loadScenarioText(kMinimal, "t.yaml", {"world.points[3].count=1"}));
    CHECK(d.file == "<override 1>");
    CHECK(d.message == "index 3 out of range: 'world.points' has 1 item");
  }
  SECTION("malformed") {
    const auto r = sim::loadScenarioText(kMinimal, "t.yaml", {"camera.frame_rate", "=3", "world..x=1", "a=[1,"});
    INFO(allErrors(r));
    REQUIRE(r.errors.size() == 4);
    CHECK(r.errors[0].file == "<override 1>");
    CHECK(r.errors[0].message.find("has no '='") != std::string::npos);
    CHECK(r.errors[1].file == "<override 2>");
    CHECK(r.errors[1].message.find("empty key path") != std::string::npos);
    CHECK(r.errors[2].file == "<override 3>");
    CHECK(r.errors[2].message.find("malformed key path 'world..x'") != std::string::npos);
    CHECK(r.errors[3].file == "<override 4>");
    CHECK(r.errors[3].message.find("YAML syntax error") != std::string::npos);
  }
}

TEST_CASE("the hash ignores comments and layout", "[scenario][unit]") {
  const std::string relaid = "# a comment\n"
                             "duration:   2   # seconds\n"
                             "camera:\n"
                             "  intrinsics:\n"
                             "    fx: 500\n    fy: 500\n    cx: 319.5\n    cy: 239.5\n    width: 640\n    height: 480\n"
                             "  trajectory: {type: static, position: [0,0,1.5]}\n"
                             "\n"
                             "world:\n"
                             "  points:\n"
                             "  - {type: volume, count: 100, min: [2, -2, 0], max: [6, 2, 2]}\n";
  const auto a = sim::loadScenarioText(kMinimal, "a.yaml");
  const auto b = sim::loadScenarioText(relaid, "b.yaml");
  INFO(allErrors(a) + allErrors(b));
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(a.scenario->canonical == b.scenario->canonical);
  const std::string h = sim::scenarioHash(*a.scenario);
  CHECK(h == sim::scenarioHash(*b.scenario));
  REQUIRE(h.size() == 16);
  CHECK(h.find_first_not_of("0123456789abcdef") == std::string::npos);

  std::string changed = kMinimal;
  changed.replace(changed.find("count: 100"), 10, "count: 101");
  const auto c = sim::loadScenarioText(changed, "a.yaml");
  REQUIRE(c.ok());
  CHECK(sim::scenarioHash(*c.scenario) != h);
}

TEST_CASE("estimator.trackers: type bot turns them on with the known camera, sections and mistakes", "[scenario][unit]") {
  SECTION("type bot") {
    const sim::LoadResult r = sim::loadScenarioText(kMinimal + "estimator:\n  type: bot\n", "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.ok());
    // The file says nothing of the trackers: the type implies them, resolved by the factory.
    CHECK_FALSE(r.scenario->estimator.trackers.enabled.has_value());
    const sim::EstimatorConfig e = sim::resolveEstimatorConfig(r.scenario->estimator);
    const sim::TrackerConfig& t = e.trackers;
    CHECK(e.type == sim::EstimatorConfig::Type::Bot);
    CHECK(*t.enabled);
    CHECK(*t.ego_motion == sim::TrackerConfig::EgoMotion::KnownCamera);
    CHECK(t.init == sim::TrackerConfig::Init::Prior);
    CHECK(t.bank.bot.inverse_depth_mean == 0.25);
  }
  SECTION("a trackers section with every key") {
    const std::string text = kMinimal +
                             "estimator:\n  type: oracle\n  trackers:\n    ego_motion: known_camera\n    init: truth_sampled\n"
                             "    prior: {inverse_depth_mean: 0.2, inverse_depth_sigma: 0.1, sigma_velocity: 0.4}\n"
                             "    sigma_acc: 0.03\n    gate_probability: 0.99\n    max_trackers: 7\n"
                             "    delete_after_misses: 4\n";
    const sim::LoadResult r = sim::loadScenarioText(text, "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.ok());
    const sim::EstimatorConfig e = sim::resolveEstimatorConfig(r.scenario->estimator);
    const sim::TrackerConfig& t = e.trackers;
    CHECK(e.type == sim::EstimatorConfig::Type::Oracle);
    CHECK(*t.enabled);
    CHECK(*t.ego_motion == sim::TrackerConfig::EgoMotion::KnownCamera);
    CHECK(t.init == sim::TrackerConfig::Init::TruthSampled);
    CHECK(t.bank.bot.inverse_depth_mean == 0.2);
    CHECK(t.bank.bot.inverse_depth_sigma == 0.1);
    CHECK(t.bank.bot.sigma_velocity == 0.4);
    CHECK(t.bank.bot.sigma_acc == 0.03);
    CHECK(t.bank.bot.gate_probability == 0.99);
    CHECK(t.bank.max_trackers == 7);
    CHECK(t.bank.delete_after_misses == 4);
  }
  SECTION("no section: no trackers, SLAM on every feature") {
    const sim::LoadResult r = sim::loadScenarioText(kMinimal, "t.yaml");
    REQUIRE(r.ok());
    CHECK_FALSE(*sim::resolveEstimatorConfig(r.scenario->estimator).trackers.enabled);
  }
  SECTION("monoslam with trackers enabled is refused: that is the oracle, and must say so") {
    const std::string text = kMinimal + "estimator:\n  type: monoslam\n  trackers:\n    enabled: true\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    CHECK(d.path == "estimator.trackers.enabled");
    CHECK(d.message.find("'oracle'") != std::string::npos);
    // A trackers section without `enabled` stays unused, so that --set estimator.type can switch.
    const std::string unused = kMinimal + "estimator:\n  type: monoslam\n  trackers:\n    max_trackers: 3\n";
    const sim::LoadResult r = sim::loadScenarioText(unused, "t.yaml");
    REQUIRE(r.ok());
    CHECK_FALSE(*sim::resolveEstimatorConfig(r.scenario->estimator).trackers.enabled);
  }
  SECTION("a Scenario built in C++ resolves as the same one loaded from a file") {
    sim::EstimatorConfig c;
    c.type = sim::EstimatorConfig::Type::MonoSlamBot;
    const sim::EstimatorConfig e = sim::resolveEstimatorConfig(c);
    CHECK(*e.trackers.enabled);
    CHECK(*e.trackers.ego_motion == sim::TrackerConfig::EgoMotion::SlamCamera);
    CHECK(e.monoslam.consistency_window == 8);
    const sim::LoadResult r = sim::loadScenarioText(kMinimal + "estimator:\n  type: monoslambot\n", "t.yaml");
    REQUIRE(r.ok());
    CHECK(sim::resolveEstimatorConfig(r.scenario->estimator).monoslam.consistency_window == 8);
  }
  SECTION("type bot cannot take the SLAM camera") {
    const std::string text = kMinimal + "estimator:\n  type: bot\n  trackers:\n    ego_motion: slam_camera\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "slam_camera");
    CHECK(d.path == "estimator.trackers.ego_motion");
    CHECK(d.message.find("known_camera") != std::string::npos);
  }
  SECTION("an unknown ego-motion source lists the valid ones") {
    const std::string text = kMinimal + "estimator:\n  trackers:\n    ego_motion: imu\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "imu");
    CHECK(d.message.find("known_camera") != std::string::npos);
    CHECK(d.message.find("slam_camera") != std::string::npos);
  }
  SECTION("a misspelt key") {
    const std::string text = kMinimal + "estimator:\n  trackers:\n    sigma_accel: 0.1\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    CHECK(d.path == "estimator.trackers.sigma_accel");
    CHECK(d.message.find("sigma_acc") != std::string::npos);
  }
}

TEST_CASE("the consistency watch statistic is read from estimator.classifier", "[scenario][unit]") {
  const std::string file = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml";
  using CS = slam::MonoSlamOptions::ConsistencyStatistic;
  sim::LoadResult lr = sim::loadScenarioFile(file, {"estimator.type=monoslambot"});
  REQUIRE(lr.ok());
  CHECK(lr.scenario->estimator.monoslam.consistency_statistic == CS::MeanInnovation);
  CHECK(sim::resolveEstimatorConfig(lr.scenario->estimator).monoslam.consistency_window == 8);
  lr = sim::loadScenarioFile(file, {"estimator.classifier.consistency_statistic=chi_square_sum"});
  REQUIRE(lr.ok());
  CHECK(lr.scenario->estimator.monoslam.consistency_statistic == CS::ChiSquareSum);
  lr = sim::loadScenarioFile(file, {"estimator.classifier.consistency_statistic=median"});
  REQUIRE_FALSE(lr.ok());
  CHECK(sim::formatDiagnostic(lr.errors.front()).find("mean_innovation") != std::string::npos);
}

TEST_CASE("estimator.update and estimator.ransac select and set 1-point RANSAC, and sensor.outlier_radius_px", "[scenario][unit]") {
  const std::string file = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml";
  using U = slam::MonoSlamOptions::UpdateMethod;
  sim::LoadResult lr = sim::loadScenarioFile(file, {});
  REQUIRE(lr.ok());
  CHECK(lr.scenario->estimator.monoslam.update_method == U::Gating);
  CHECK(lr.scenario->sensor.outlier_radius == 0.0);
  lr = sim::loadScenarioFile(file, {"estimator.update=one_point_ransac", "estimator.ransac.inlier_threshold_px=1.5",
                                    "estimator.ransac.probability=0.95", "estimator.ransac.max_hypotheses=30",
                                    "estimator.ransac.rescue_probability=0.999", "sensor.outlier_radius_px=12"});
  REQUIRE(lr.ok());
  const slam::MonoSlamOptions& o = lr.scenario->estimator.monoslam;
  CHECK(o.update_method == U::OnePointRansac);
  CHECK(o.ransac.inlier_threshold == 1.5);
  CHECK(o.ransac.probability == 0.95);
  CHECK(o.ransac.max_hypotheses == 30);
  CHECK(o.ransac.rescue_probability == 0.999);
  CHECK(lr.scenario->sensor.outlier_radius == 12.0);
  lr = sim::loadScenarioFile(file, {"estimator.update=ransac"});
  REQUIRE_FALSE(lr.ok());
  CHECK(sim::formatDiagnostic(lr.errors.front()).find("one_point_ransac") != std::string::npos);
  for (const char* bad : {"estimator.ransac.inlier_threshold_px=0", "estimator.ransac.probability=1",
                          "estimator.ransac.max_hypotheses=0", "sensor.outlier_radius_px=-1"}) {
    lr = sim::loadScenarioFile(file, {bad});
    INFO(bad);
    CHECK_FALSE(lr.ok());
  }
}

TEST_CASE("camera.jitter type process_model: keys, defaults and errors", "[scenario][unit][process_motion]") {
  const auto withJitter = [](const std::string& jitter) {
    std::string t = kMinimal;
    t.insert(t.find("world:"), "  jitter: " + jitter + "\n");
    return t;
  };
  SECTION("values in SI, the filter's units; sinusoids is the default type") {
    const auto r = sim::loadScenarioText(withJitter("{type: process_model, linear_acc: 0.1, angular_acc: 0.05}"), "t.yaml");
    INFO(allErrors(r));
    REQUIRE(r.ok());
    const sim::JitterConfig& j = r.scenario->camera.jitter;
    CHECK(j.type == sim::JitterConfig::Type::ProcessModel);
    CHECK(j.linear_acc == 0.1);
    CHECK(j.angular_acc == 0.05);
    const auto d = sim::loadScenarioText(withJitter("{translation_mm: 1}"), "t.yaml");
    REQUIRE(d.ok());
    CHECK(d.scenario->camera.jitter.type == sim::JitterConfig::Type::Sinusoids);
    const auto e = sim::loadScenarioText(withJitter("{type: sinusoids, translation_mm: 1}"), "t.yaml");
    REQUIRE(e.ok());
    CHECK(e.scenario->camera.jitter.translation_rms == Approx(1e-3));
    CHECK(e.scenario->camera.jitter.linear_acc == 0);
  }
  SECTION("a misspelt type") {
    const std::string text = withJitter("{type: process_modle, linear_acc: 0.1}");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "process_modle");
    CHECK(d.path == "camera.jitter.type");
    CHECK(d.message == "expected one of sinusoids, process_model; got 'process_modle'; did you mean 'process_model'?");
  }
  SECTION("a key of the other type, both ways") {
    const std::string text = withJitter("{type: process_model, linear_acc: 0.1, translation_mm: 1}");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "translation_mm");
    CHECK(d.path == "camera.jitter.translation_mm");
    CHECK(d.message == "key 'translation_mm' is not used by jitter type 'process_model'");
    const std::string t2 = withJitter("{translation_mm: 1, angular_acc: 0.1}");
    const auto d2 = onlyError(sim::loadScenarioText(t2, "t.yaml"));
    CHECK(d2.path == "camera.jitter.angular_acc");
    CHECK(d2.message == "key 'angular_acc' is not used by jitter type 'sinusoids'");
  }
  SECTION("a negative density") {
    const std::string text = withJitter("{type: process_model, linear_acc: 0.1, angular_acc: -2}");
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    checkAt(d, text, "-2");
    CHECK(d.path == "camera.jitter.angular_acc");
    CHECK(d.message == "must be >= 0, got -2");
  }
  SECTION("with an IMU, refused by name") {
    const std::string text = withJitter("{type: process_model, linear_acc: 0.1}") + "sensors:\n  - imu: {}\n";
    const auto d = onlyError(sim::loadScenarioText(text, "t.yaml"));
    CHECK(d.path == "sensors");
    CHECK(d.message.find("camera.jitter type 'process_model'") != std::string::npos);
    CHECK(d.message.find("an accelerometer cannot sample") != std::string::npos);
  }
  SECTION("set from the command line over a hand-shake") {
    const auto r = sim::loadScenarioText(withJitter("{translation_mm: 1}"), "t.yaml",
                                         {"camera.jitter.type=process_model"});
    const auto d = onlyError(r);
    CHECK(d.path == "camera.jitter.translation_mm");
  }
}

TEST_CASE("behaviour.max_accel: read for the walking behaviours, refused for bounce and below 0", "[scenario][unit]") {
  auto load = [](const std::vector<std::string>& overrides) {
    return sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml", overrides);
  };
  const auto ok = load({"world.objects[1].behaviour.max_accel=2.5"});
  INFO(allErrors(ok));
  REQUIRE(ok.ok());
  CHECK(ok.scenario->world.objects[1].behaviour.max_accel == 2.5);
  CHECK(ok.scenario->world.objects[0].behaviour.max_accel == 0.0);  // off unless given
  const auto neg = load({"world.objects[2].behaviour.max_accel=-1"});
  REQUIRE(neg.errors.size() == 1);
  CHECK(neg.errors[0].path == "world.objects[2].behaviour.max_accel");
  CHECK(neg.errors[0].message == "must be >= 0, got -1");
  const auto bounce = load({"world.objects[0].behaviour={type: bounce, velocity: [1, 0], max_accel: 2}"});
  REQUIRE(bounce.errors.size() == 1);
  CHECK(bounce.errors[0].path == "world.objects[0].behaviour.max_accel");
  CHECK(bounce.errors[0].message == "key 'max_accel' is not used by behaviour type 'bounce'");
}
