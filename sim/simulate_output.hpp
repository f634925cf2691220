#pragma once
// `slambot simulate`: run a scenario without an estimator and write its truth and
// measurements (formats in docs/output-formats.md). Output appears complete or not at all.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/scenario.hpp"

namespace sim {

struct SimulateOptions {
  std::string out_dir;        ///< target folder, created; must not exist unless overwrite
  bool overwrite = false;     ///< replace an existing folder (only once the new one is complete)
  std::uint64_t run = 0;      ///< run index of the random streams
  /// Called after each frame with (frames done, total frames); may be empty.
  std::function<void(int, int)> progress;
};

/// Simulate and write the files; returns the summary also written to summary.json.
/// Throws OutputError (sim/output_dir.hpp) when the output cannot be written; nothing is
/// left at the target in that case.
nlohmann::json simulateToDirectory(const Scenario& scenario, const SimulateOptions& options);

/// Version string compiled into the outputs ("0.1.0+<commit>").
std::string versionString();

/// v as a JSON number when finite, else null (JSON has no NaN): how every summary file
/// writes a figure that may be missing.
nlohmann::json nanToNull(double v);

}  // namespace sim
