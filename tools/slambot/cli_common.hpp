#pragma once
// Shared pieces of the slambot command line: exit codes and the one place that turns a
// library's exception into a message and an exit code, scenario loading with printed
// diagnostics, progress on stderr, and the registry through which each command file adds
// its subcommand. Only the CLI prints; the libraries return.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "sim/run_estimate.hpp"
#include "sim/scenario.hpp"

namespace cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   ///< failure while running or writing
constexpr int kExitBadInput = 2;  ///< bad arguments or input files
/// `mc`, `merge`: the batch was run and written, but gives no usable result (every completed
/// run diverged), or fails the health criterion asked for by --fail-on-diverged or
/// --fail-on-inconsistent (docs/montecarlo.md, "Exit codes").
constexpr int kExitNoResult = 3;

/// Runs a command's body and turns an exception escaping it into one line on stderr,
/// "slambot <verb>: <what>", and an exit code: kExitBadInput for a request that cannot be done
/// as asked (sim::BatchError, sim::ObserveError, sim::OutputRefused: an existing --out,
/// std::invalid_argument), kExitFailure for a
/// failure while running or writing (sim::OutputError, any other std::exception). Returns the
/// body's own code when it returns. main() runs every command through it, so a command throws
/// rather than catching.
int runReportingErrors(const std::string& verb, const std::function<int()>& body);

/// Load a scenario, printing every diagnostic to stderr; false when it has errors.
/// `writes`: the verb writes files, so a failure says "nothing written" (not for validate).
bool loadOrReport(const std::string& path, const std::vector<std::string>& overrides, sim::Scenario* out,
                  bool writes = true);

/// Above these a command refuses to start without --allow-large: the memory it would need
/// and the bytes it would write, as sim/run_estimate.hpp estimates them [bytes].
constexpr double kLargeMemoryBytes = 4e9;
constexpr double kLargeOutputBytes = 20e9;

/// Throws std::invalid_argument (exit 2) naming the estimate, its basis, the threshold and
/// the flag when `e` is above a threshold and `allow_large` is false.
void checkResources(const std::string& what, const sim::ResourceEstimate& e, bool allow_large);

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
/// Checks a seed or run index given on the command line: a decimal integer in [0, 2^63 - 1],
/// the range the scenario file's `seed` accepts. Larger values are refused instead of being
/// clamped to 2^63 - 1 (which made different requested seeds the same experiment).
extern const CLI::Validator kSeedRange;

/// Counts given on the command line (--runs, --jobs): a decimal integer from 1 (kPositiveCount)
/// or 0 (kCount) to 2^31 - 1. CLI11's own range check printed its bound, 1.797e308, with 300
/// digits.
extern const CLI::Validator kPositiveCount;
extern const CLI::Validator kCount;
/// A number > 0 (kPositiveReal) or >= 0 (kNonNegativeReal), with a plain message.
extern const CLI::Validator kPositiveReal;
extern const CLI::Validator kNonNegativeReal;
/// A folder name given with --out: not empty (`--out ""` used to write nothing, or the default).
extern const CLI::Validator kFolderName;

struct RegisterCommand {
  RegisterCommand(int order, CommandSetup setup);
};

std::vector<std::pair<int, CommandSetup>>& commandRegistry();

/// --frames "A:B" -> [A, B) within [0, count] (A included, B not); std::invalid_argument with
/// the expected form otherwise (`render`, `export`).
void parseFrameRange(const std::string& text, int count, int* first, int* end);

}  // namespace cli
