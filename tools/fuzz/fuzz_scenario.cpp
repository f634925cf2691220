// Fuzz target: the scenario loader with --set overrides (sim::loadScenarioText), then what
// `slambot validate` and `simulate`/`run` do with an accepted scenario before they start (the
// hash, the resource estimates), then the first frames of its simulation: world generation,
// Box2D, trajectory, hand-shake, sensor and IMUs. A scenario that passes the loader must
// simulate without a crash, an exception or undefined behaviour. (Image mode renders with
// OSMesa and is left to the tests; a scenario estimated above 64 MB is only loaded.)
//
// Input: a scenario file. Each line "#set KEY=VALUE" (a YAML comment, so the file stays a
// scenario) also becomes an override, in file order, as `--set KEY=VALUE` would.
//
// Built two ways (tools/fuzz/CMakeLists.txt): with libFuzzer (clang, SLAMBOT_FUZZ=ON,
// tools/fuzz/run) and with tools/fuzz/corpus_main.cpp, which replays the committed corpus
// tests/fuzz/scenario/ in the default test run.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/run_estimate.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"

namespace {

std::vector<std::string> overridesIn(const std::string& text) {
  std::vector<std::string> out;
  const std::string tag = "#set ";
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    if (text.compare(pos, tag.size(), tag) == 0) out.push_back(text.substr(pos + tag.size(), end - pos - tag.size()));
    pos = end + 1;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const sim::LoadResult r = sim::loadScenarioText(text, "fuzz.yaml", overridesIn(text));
  for (const sim::Diagnostic& d : r.errors) {
    // Every diagnostic must format (the CLI prints each one).
    if (sim::formatDiagnostic(d).empty()) __builtin_trap();
  }
  if (!r.ok()) return 0;
  const sim::Scenario& s = *r.scenario;
  if (sim::scenarioHash(s).size() != 16) __builtin_trap();
  // The checks simulate, run and mc make before starting.
  const sim::ResourceEstimate a = sim::estimateSimulate(s);
  const sim::ResourceEstimate b = sim::estimateRun(s, true);
  const sim::ResourceEstimate c = sim::estimateBatch(s, 300, 2);
  if (!(a.memory_bytes >= 0) || !(b.memory_bytes >= 0) || !(c.output_bytes >= 0)) __builtin_trap();
  (void)sim::formatBytes(b.memory_bytes);
  if (s.sensor.type != sim::SensorConfig::Type::Projection || a.memory_bytes > 64e6) return 0;
  sim::Simulation simulation(s, 0);
  for (int k = 0; k < 3 && !simulation.done(); ++k) simulation.step();
  return 0;
}
