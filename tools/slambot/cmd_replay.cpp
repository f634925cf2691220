// `slambot replay`: the scenario's estimator on a recorded folder's measurements, scored
// against its truth, with no simulation in the loop.
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "run_report.hpp"
#include "sim/output_dir.hpp"
#include "sim/replay/replay.hpp"

namespace {

struct ReplayArgs {
  std::string dir, out;
  std::vector<std::string> overrides;
  bool force = false;
  bool fail_on_diverged = false, fail_on_inconsistent = false;
};

int runReplay(const ReplayArgs& a) {
  sim::RecordedScenario rs = sim::loadRecordedScenario(a.dir, a.overrides);
  if (!rs.load.ok()) {
    for (const sim::Diagnostic& d : rs.load.errors) std::cerr << sim::formatDiagnostic(d) << "\n";
    std::cerr << "slambot replay: " << a.dir << ": its scenario.yaml cannot be used (above)\n";
    return cli::kExitBadInput;
  }
  const sim::Scenario& s = *rs.load.scenario;
  if (!a.out.empty()) {
    try {
      sim::checkOutputTarget(a.out, a.force);
    } catch (const sim::OutputError& e) {
      std::cerr << "slambot replay: " << e.what() << "\n";
      return cli::kExitFailure;
    }
  }
  sim::RunOptions o;
  o.run = rs.run;
  o.record_trackers = !a.out.empty();  // trackers.csv
  cli::Progress progress("replay " + s.name + ": frame");
  o.progress = [&](int d, int t) { progress(d, t); };
  sim::RunResult r;
  try {
    r = sim::replayFolder(s, a.dir, o);
  } catch (const sim::RecordError& e) {
    std::cerr << "slambot replay: " << e.what() << "\n";
    return cli::kExitBadInput;
  }
  const nlohmann::json j = sim::runSummary(s, r);
  if (!a.out.empty()) {
    try {
      sim::writeRunDirectory(s, r, a.out, a.force);
    } catch (const sim::OutputError& e) {
      std::cerr << "slambot replay: " << e.what() << "\n";
      return cli::kExitFailure;
    }
  }
  cli::printRunReport(s, r, j);
  if (!a.out.empty()) std::printf("written       %s/\n", a.out.c_str());
  return cli::runExitCode(r, a.fail_on_diverged, a.fail_on_inconsistent, "replay");
}

const cli::RegisterCommand kReplay(35, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* c = app.add_subcommand(
      "replay", "Run the scenario's estimator on the measurements of a recorded folder (slambot simulate) and score it");
  c->add_option("dir", a->dir, "Folder with scenario.yaml, measurements.csv and the truth files")->required();
  c->add_option("--out", a->out, "Output folder, as `slambot run --out` (must not exist unless --force)")
      ->check(cli::kFolderName);
  c->add_option("--set", a->overrides, "Override a value of the folder's scenario: key.path=value (repeatable)");
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  c->add_flag("--fail-on-diverged", a->fail_on_diverged, "Exit 3 if the run diverged (its files are still written)");
  c->add_flag("--fail-on-inconsistent", a->fail_on_inconsistent,
              "Exit 3 if the run diverged or failed the innovation health check (files still written)");
  return [a, c]() { return *c ? runReplay(*a) : -1; };
});

}  // namespace
