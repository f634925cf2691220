// sim::writeRenderDirectory, the folder writer of `slambot render`: it checks the request
// before it writes anything, and its files are the same bytes every time.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <stdexcept>

#include "sim/render_output.hpp"
#include "sim/scenario_loader.hpp"
#include "tests/support/files.hpp"

namespace fs = std::filesystem;

namespace {

sim::Scenario room(std::vector<std::string> overrides = {}) {
  sim::LoadResult r =
      sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml", overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  return *r.scenario;
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_render_out_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

}  // namespace

TEST_CASE("writeRenderDirectory refuses a bad request before writing anything", "[render][unit]") {
  const sim::Scenario s = room({"duration=1"});  // 31 frames
  const fs::path out = scratch("bad");
  sim::RenderOutputOptions o;
  o.out = out.string();
  for (const auto& [first, end] : std::vector<std::pair<int, int>>{{3, 3}, {5, 2}, {0, 32}, {-1, 2}}) {
    INFO(first << ":" << end);
    o.first = first;
    o.end = end;
    CHECK_THROWS_AS(sim::writeRenderDirectory(s, o), std::invalid_argument);
    CHECK_FALSE(fs::exists(out));
  }
  o.first = 0;
  o.end = 2;
  o.video = true;
  try {
    sim::writeRenderDirectory(room({"duration=1", "estimator.type=bot"}), o);
    FAIL("no error for --video with estimator type bot");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("'bot'") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("writeRenderDirectory writes the same bytes every time", "[render][scenario]") {
  const sim::Scenario s = room({"duration=1"});
  const fs::path a = scratch("a"), b = scratch("b");
  sim::RenderOutputOptions o;
  o.first = 1;
  o.end = 3;
  int calls = 0;
  o.progress = [&](int done, int total) {
    ++calls;
    CHECK(total == 2);
    CHECK(done == calls);
  };
  o.out = a.string();
  const sim::RenderOutcome ra = sim::writeRenderDirectory(s, o);
  o.out = b.string();
  calls = 0;
  sim::writeRenderDirectory(s, o);
  CHECK(ra.frames == 2);
  CHECK(ra.scenario_hash == sim::scenarioHash(s));
  CHECK_FALSE(ra.renderer.empty());
  CHECK_FALSE(fs::exists(a / "frame_000000.png"));
  for (const char* f : {"frame_000001.png", "depth_000001.png", "id_000002.png", "render.json", ".slambot-output.json"}) {
    INFO(f);
    CHECK(slambot_test::slurp(a / f) == slambot_test::slurp(b / f));
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("writeRenderDirectory renders with image mode's texture density, sensor.texels_per_m", "[render][scenario]") {
  // The PNGs are the images image mode tracks: at another texel density the colour differs,
  // while depth and ids (geometry) do not.
  const fs::path a = scratch("tex64"), b = scratch("tex16");
  sim::RenderOutputOptions o;
  o.first = 0;
  o.end = 1;
  o.out = a.string();
  sim::writeRenderDirectory(room({"duration=1", "sensor.type=image"}), o);
  o.out = b.string();
  sim::writeRenderDirectory(room({"duration=1", "sensor.type=image", "sensor.texels_per_m=16"}), o);
  CHECK(slambot_test::slurp(a / "frame_000000.png") != slambot_test::slurp(b / "frame_000000.png"));
  CHECK(slambot_test::slurp(a / "depth_000000.png") == slambot_test::slurp(b / "depth_000000.png"));
  CHECK(slambot_test::slurp(a / "id_000000.png") == slambot_test::slurp(b / "id_000000.png"));
  fs::remove_all(a);
  fs::remove_all(b);
}
