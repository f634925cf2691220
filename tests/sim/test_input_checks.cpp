// Scenario text a hostile user can write that the YAML parser accepts but a scenario must
// not hold (issue 13, "Nothing lost, nothing crashes"): bytes that are not UTF-8, an
// unterminated quote, nesting past the parser's limit, list indices that overflow, sizes
// without a bound, geometry that cannot be built. Each must give one clear error at its
// place, and never an exception.

#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "sim/scenario_loader.hpp"
#include "sim/utf8.hpp"

namespace {

std::string allErrors(const sim::LoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += sim::formatDiagnostic(e) + "\n";
  return s;
}

/// The first error of a load that must fail; the load must not throw.
sim::Diagnostic firstError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  sim::LoadResult r;
  REQUIRE_NOTHROW(r = sim::loadScenarioText(text, "probe.yaml", overrides));
  INFO(allErrors(r));
  REQUIRE_FALSE(r.ok());
  REQUIRE_FALSE(r.errors.empty());
  return r.errors[0];
}

const std::string kMinimal =
    "duration: 2\n"
    "camera:\n"
    "  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}\n"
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

TEST_CASE("utf8: valid text passes, malformed bytes are found and escaped", "[scenario][unit]") {
  CHECK(sim::firstInvalidUtf8("plain ascii") == std::string::npos);
  CHECK(sim::firstInvalidUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x99\x82") == std::string::npos);
  CHECK(sim::firstInvalidUtf8("caf\xe9") == 3);             // Latin-1 e-acute
  CHECK(sim::firstInvalidUtf8("ab\xc3") == 2);              // truncated sequence
  CHECK(sim::firstInvalidUtf8("\xc0\xaf") == 0);            // overlong '/'
  CHECK(sim::firstInvalidUtf8("x\xed\xa0\x80") == 1);       // a surrogate
  CHECK(sim::firstInvalidUtf8("\xf4\x90\x80\x80") == 0);    // above U+10FFFF
  CHECK(sim::escapeInvalidUtf8("caf\xe9.yaml") == "caf\\xE9.yaml");
  CHECK(sim::escapeInvalidUtf8("caf\xc3\xa9") == "caf\xc3\xa9");
}

TEST_CASE("a name that is not UTF-8 is an error at its key, not an abort when JSON is written", "[scenario][unit]") {
  // Before: validate said ok; simulate and run died in nlohmann's type_error.316 after the run.
  const sim::Diagnostic d = firstError("name: \"caf\xe9\"\n" + kMinimal);
  CHECK(d.line == 1);
  CHECK(d.column == 7);
  CHECK(d.path == "name");
  CHECK(d.message.find("not valid UTF-8") != std::string::npos);
  CHECK(d.message.find("0xE9") != std::string::npos);
  // Through an override too, attributed to it.
  const sim::Diagnostic o = firstError(kMinimal, {"name=caf\xe9"});
  CHECK(o.file == "<override 1>");
  CHECK(o.message.find("not valid UTF-8") != std::string::npos);
}

TEST_CASE("a scenario file name that is not UTF-8 gives an escaped default name", "[scenario][unit]") {
  const sim::LoadResult r = sim::loadScenarioText(kMinimal, "/tmp/sc\xe9n.yaml");
  INFO(allErrors(r));
  REQUIRE(r.ok());
  CHECK(r.scenario->name == "sc\\xE9n");
  CHECK(r.scenario->source_path == "/tmp/sc\xe9n.yaml");  // still the path that opens it
}

TEST_CASE("an unterminated quote is reported at the quote, alone", "[scenario][unit]") {
  // Before: the string ran to the end of the file and the loader said the keys after it
  // ("duration", "camera", "world") were missing, at line 1.
  const std::string text = "name: ok\ndescription: \"a quote never closed\n" + kMinimal;
  sim::LoadResult r = sim::loadScenarioText(text, "probe.yaml");
  INFO(allErrors(r));
  REQUIRE(r.errors.size() == 1);
  CHECK(r.errors[0].line == 2);
  CHECK(r.errors[0].column == 14);
  CHECK(r.errors[0].path == "description");
  CHECK(r.errors[0].message.find("unterminated quoted string") != std::string::npos);
  // Single quotes, with '' (an escaped quote) inside a closed string not mistaken for the end.
  r = sim::loadScenarioText("name: 'it''s closed'\n" + kMinimal, "probe.yaml");
  CHECK(r.ok());
  r = sim::loadScenarioText("name: 'it''s not\n" + kMinimal, "probe.yaml");
  REQUIRE(r.errors.size() == 1);
  CHECK(r.errors[0].message.find("unterminated") != std::string::npos);
  // An escaped double quote inside a closed string is not its end either.
  r = sim::loadScenarioText("description: \"say \\\"hi\\\"\"\n" + kMinimal, "probe.yaml");
  INFO(allErrors(r));
  CHECK(r.ok());
}

TEST_CASE("nesting too deep names the limit and the place", "[scenario][unit]") {
  // Before: "YAML syntax error: bad file" (yaml-cpp's recursion guard, near 500 levels).
  const std::string deep = "name: x\na: " + std::string(2500, '[') + std::string(2500, ']') + "\n";
  sim::Diagnostic d = firstError(deep);
  CHECK(d.message.find("nesting deeper than 100 levels") != std::string::npos);
  CHECK(d.line == 2);
  // Below the parser's guard, our own limit: the same message, at the list that is too deep.
  const std::string mid = "name: x\na: " + std::string(150, '[') + std::string(150, ']') + "\n";
  d = firstError(mid);
  CHECK(d.message.find("nesting deeper than 100 levels") != std::string::npos);
  CHECK(d.line == 2);
  CHECK(d.column == 3 + 100);  // level 101: the root map, then the 100th "[" (column 3 + k for the k-th)
  // 50 levels are read (and then refused as an unknown key, not for their nesting).
  const std::string ok_depth = kMinimal + "a: " + std::string(50, '[') + std::string(50, ']') + "\n";
  CHECK(firstError(ok_depth).message.find("unknown key 'a'") != std::string::npos);
}

TEST_CASE("an alias bomb is refused instead of being expanded", "[scenario][unit]") {
  std::string text = kMinimal + "extra:\n  l0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i <= 8; ++i) {
    text += "  l" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  const sim::Diagnostic d = firstError(text);  // 10^9 values when expanded
  CHECK(d.message.find("once aliases") != std::string::npos);
}

TEST_CASE("a --set list index too large for an integer is an error naming the override", "[scenario][unit]") {
  // Before: std::stoul threw out_of_range ("slambot run: stoul", exit 1) - or SIGABRT.
  for (const std::string& o : std::vector<std::string>{"world.points[99999999999999999999].count=1", "world.points.99999999999999999999.count=1",
                               "world.points[2000000].count=1"}) {
    const sim::Diagnostic d = firstError(kMinimal, {o});
    INFO(o << ": " << sim::formatDiagnostic(d));
    CHECK(d.file == "<override 1>");
    CHECK(d.message.find("out of range") != std::string::npos);
  }
  // An index in range of the integer but past the list is the ordinary message.
  const sim::Diagnostic d = firstError(kMinimal, {"world.points[7].count=1"});
  CHECK(d.message.find("index 7 out of range: 'world.points' has 1 item") != std::string::npos);
}

TEST_CASE("an object inside a wall or an obstacle, or overlapping another, is refused at the object",
          "[scenario][unit]") {
  // Before: accepted; Box2D pushed the bodies apart on the first step.
  const std::string walls =
      "  walls:\n"
      "    - {name: north, from: [-5, 3], to: [5, 3], thickness: 0.2}\n"
      "  obstacles:\n"
      "    - {name: pillar, shape: circle, radius: 0.3, position: [0, -2]}\n"
      "  objects:\n";
  const auto object = [](const std::string& name, const std::string& where) {
    return "    - {name: " + name + ", shape: circle, radius: 0.25, position: " + where +
           ", behaviour: {type: constant_velocity, velocity: [0.1, 0]}}\n";
  };
  sim::Diagnostic d = firstError(kMinimal + walls + object("w", "[1, 2.9]"));
  CHECK(d.path == "world.objects[0]");
  CHECK(d.line == 18);
  CHECK(d.message == "starts inside wall 0 ('north') (their footprints overlap at t = 0); move it clear");
  d = firstError(kMinimal + walls + object("p", "[0.4, -2]"));
  CHECK(d.message.find("starts inside obstacle 0 ('pillar')") != std::string::npos);
  d = firstError(kMinimal + walls + object("a", "[1, 0]") + object("b", "[1.3, 0.1]"));
  CHECK(d.path == "world.objects[1]");
  CHECK(d.message.find("overlaps object 0 ('a') at t = 0") != std::string::npos);
  // A box turned by its yaw: clear of the wall at 0 deg, into it at 90 deg.
  const std::string box = "    - {name: box, size: [2.0, 0.2], yaw_deg: YAW, position: [0, 2.2], "
                          "behaviour: {type: constant_velocity, velocity: [0.1, 0]}}\n";
  std::string at0 = box, at90 = box;
  at0.replace(at0.find("YAW"), 3, "0");
  at90.replace(at90.find("YAW"), 3, "90");
  sim::LoadResult r = sim::loadScenarioText(kMinimal + walls + at0, "probe.yaml");
  INFO(allErrors(r));
  CHECK(r.ok());
  CHECK(firstError(kMinimal + walls + at90).message.find("starts inside wall 0") != std::string::npos);
  // Objects that only touch, or stand clear, are fine.
  r = sim::loadScenarioText(kMinimal + walls + object("a", "[1, 0]") + object("b", "[1.5, 0]"), "probe.yaml");
  INFO(allErrors(r));
  CHECK(r.ok());
}

TEST_CASE("a known target behind the camera is refused at its point", "[scenario][unit]") {
  // The static camera of kMinimal looks along +x from (0, 0, 1.5).
  const std::string target = "  target:\n    points:\n      - [3, 0, 1]\n      - [-2, 0.5, 1]\n";
  const sim::Diagnostic d = firstError(kMinimal + target);
  CHECK(d.path == "world.target.points[1]");
  CHECK(d.line == 16);
  CHECK(d.message.find("is behind the camera at t = 0 (depth -2 m along the optical axis)") != std::string::npos);
  const sim::LoadResult r = sim::loadScenarioText(kMinimal + "  target:\n    points: [[3, 0, 1], [4, 1, 0]]\n",
                                                  "probe.yaml");
  INFO(allErrors(r));
  CHECK(r.ok());
}

TEST_CASE("a known target outside the image or the sensor's depth range at t = 0 is refused at its point",
          "[scenario][unit]") {
  // kMinimal: static camera at (0, 0, 1.5) looking along +x, fx = fy = 500, 640 x 480,
  // cx = 319.5, cy = 239.5, so world (x, y, z) has pixel u = 319.5 - 500 y / x,
  // v = 239.5 - 500 (z - 1.5) / x and depth x. [3, 0, 1] is at (319.5, 322.8), well inside.
  const auto withTarget = [](const std::string& second) {
    return kMinimal + "  target:\n    points:\n      - [3, 0, 1]\n      - " + second + "\n";
  };
  // u = 319.5 - 500 * 2.5 / 3 = -97.2: left of the image.
  sim::Diagnostic d = firstError(withTarget("[3, 2.5, 1.5]"));
  INFO(sim::formatDiagnostic(d));
  CHECK(d.path == "world.target.points[1]");
  CHECK(d.line == 16);
  CHECK(d.column == 9);
  CHECK(d.message ==
        "projects to pixel (-97.1667, 239.5) at t = 0, outside the 640 x 480 image: u must be in [-0.5, 639.5), v in "
        "[-0.5, 479.5); a known target must be in view of the camera at the start");
  // Below the image: v = 239.5 + 500 * 1.5 / 3 = 489.5.
  CHECK(firstError(withTarget("[3, 0, 0]")).message.find("projects to pixel (319.5, 489.5)") != std::string::npos);
  // Beyond max_depth (50 m by default), and nearer than min_depth (0.1 m).
  d = firstError(withTarget("[60, 0, 1.5]"));
  CHECK(d.message.find("is at depth 60 m along the optical axis at t = 0, outside the sensor's depth range [0.1, 50] m") !=
        std::string::npos);
  d = firstError(withTarget("[0.05, 0, 1.5]"));
  CHECK(d.message.find("is at depth 0.05 m along the optical axis") != std::string::npos);
  // The depth limits are the sensor's: a nearer max_depth refuses a point the default takes.
  const sim::LoadResult at20 = sim::loadScenarioText(withTarget("[20, 0, 1.5]"), "probe.yaml");
  INFO(allErrors(at20));
  CHECK(at20.ok());
  d = firstError(withTarget("[20, 0, 1.5]"), {"sensor.max_depth=15"});
  CHECK(d.path == "world.target.points[1]");
  CHECK(d.message.find("outside the sensor's depth range [0.1, 15] m") != std::string::npos);
  // The sensor's margin is not applied: u = 319.5 - 500 * 1.887 / 3 = 5.0 is in the image, and
  // stays accepted with a 10 px margin (it is in view; the sensor measures it once it is 10 px in).
  const sim::LoadResult at5 = sim::loadScenarioText(withTarget("[3, 1.887, 1.5]"), "probe.yaml", {"sensor.margin_px=10"});
  INFO(allErrors(at5));
  CHECK(at5.ok());
  // Just outside the right border: u = 319.5 + 500 * 1.95 / 3 = 644.5.
  CHECK(firstError(withTarget("[3, -1.95, 1.5]")).message.find("projects to pixel (644.5, 239.5)") != std::string::npos);
  // Every point out of view gets its own error.
  sim::LoadResult both;
  REQUIRE_NOTHROW(both = sim::loadScenarioText(
                      kMinimal + "  target:\n    points: [[3, 2.5, 1.5], [-1, 0, 1], [3, 0, 1]]\n", "probe.yaml"));
  REQUIRE(both.errors.size() == 2);
  CHECK(both.errors[0].path == "world.target.points[0]");
  CHECK(both.errors[1].path == "world.target.points[1]");
}

TEST_CASE("a tab in the indentation is named as the cause of the syntax error", "[scenario][unit]") {
  // Issue "What a new user tripped over": yaml-cpp says "illegal map value" or the like and
  // nothing about the tab.
  std::string text = kMinimal;
  const std::size_t at = text.find("  trajectory:");
  REQUIRE(at != std::string::npos);
  text.replace(at, 2, "\t");  // line 4 now starts with a tab
  const sim::Diagnostic d = firstError(text);
  INFO(sim::formatDiagnostic(d));
  CHECK(d.message.find("YAML syntax error") != std::string::npos);
  CHECK(d.message.find("line 4 holds a tab at column 1: YAML indents with spaces only") != std::string::npos);
  // A syntax error without a tab gets no such hint.
  const sim::Diagnostic e = firstError("duration: [1, 2\n" + kMinimal.substr(kMinimal.find('\n') + 1));
  CHECK(e.message.find("tab") == std::string::npos);
}
