#pragma once
// Shared pieces of the slambot command line: exit codes, scenario loading with printed
// diagnostics, progress on stderr, and the registry through which each command file adds
// its subcommand. Only the CLI prints; the libraries return.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   ///< failure while running or writing
constexpr int kExitBadInput = 2;  ///< bad arguments or input files

/// Load a scenario, printing every diagnostic to stderr; false when it has errors.
bool loadOrReport(const std::string& path, const std::vector<std::string>& overrides, sim::Scenario* out);

/// Progress on stderr: a rewritten line on a terminal, a line per 10% otherwise.
class Progress {
 public:
  explicit Progress(std::string what);
  void operator()(int done, int total, const std::string& extra = "");

 private:
  std::string what_;
  bool tty_;
  double start_;
  double last_ = -1.0;
  int last_pct_ = -1;
};

/// Draw the PNGs of a run, Monte Carlo, observe or sweep folder with
/// tools/plot/slambot_plot.py into `out` (empty: the folder itself); its exit code.
int plotFolder(const std::string& dir, const std::string& out);

/// A subcommand: `setup` adds it to the app and returns the function to run when chosen.
using CommandSetup = std::function<std::function<int()>(CLI::App& app)>;

/// Registers a subcommand at static-initialisation time (one per cmd_*.cpp file).
struct RegisterCommand {
  RegisterCommand(int order, CommandSetup setup);
};

std::vector<std::pair<int, CommandSetup>>& commandRegistry();

}  // namespace cli
