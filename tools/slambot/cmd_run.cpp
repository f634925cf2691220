// `slambot run`: one scenario run with its estimator, scored against the truth.
#include <cmath>
#include <cstdio>

#include "cli_common.hpp"
#include "run_report.hpp"
#include "sim/estimation_run.hpp"
#include "sim/output_dir.hpp"

namespace {

struct RunArgs {
  std::string file, out;
  std::vector<std::string> overrides;
  long long seed = -1;
  long long run = 0;
  bool force = false;
  bool fail_on_diverged = false, fail_on_inconsistent = false;
  bool allow_large = false;
};

int runRun(const RunArgs& a) {
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s)) return cli::kExitBadInput;
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  if (!a.out.empty()) sim::checkOutputTarget(a.out, a.force);  // before the run, not after it
  cli::checkResources("this run", sim::estimateRun(s, !a.out.empty()), a.allow_large);
  sim::RunOptions o;
  o.run = static_cast<std::uint64_t>(a.run);
  o.record_trackers = !a.out.empty();  // trackers.csv
  cli::Progress progress("run " + s.name + ": frame");
  o.progress = [&](int d, int t) { progress(d, t); };
  const sim::RunResult r = sim::runEstimator(s, o);
  const nlohmann::json j = sim::runSummary(s, r);
  if (!a.out.empty()) sim::writeRunDirectory(s, r, a.out, a.force);
  cli::printRunReport(s, r, j);
  if (!a.out.empty()) std::printf("written       %s/\n", a.out.c_str());
  return cli::runExitCode(r, a.fail_on_diverged, a.fail_on_inconsistent, "run");
}

const cli::RegisterCommand kRun(30, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<RunArgs>();
  CLI::App* c = app.add_subcommand("run", "Run a scenario through its estimator and score it against the truth");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--out", a->out, "Output folder (must not exist unless --force); none: summary only")
      ->check(cli::kFolderName);
  c->add_option("--seed", a->seed, "Seed replacing the scenario's seed")->check(cli::kSeedRange);
  c->add_option("--run", a->run, "Run index of the random streams (as in a Monte Carlo batch)")
      ->check(cli::kSeedRange);
  c->add_option("--set", a->overrides, "Override a value: key.path=value (repeatable)");
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  c->add_flag("--fail-on-diverged", a->fail_on_diverged, "Exit 3 if the run diverged (its files are still written)");
  c->add_flag("--fail-on-inconsistent", a->fail_on_inconsistent,
              "Exit 3 if the run diverged or failed the innovation health check (files still written)");
  c->add_flag("--allow-large", a->allow_large, "Start even when the estimated memory or output is above the thresholds");
  return [a, c]() { return *c ? runRun(*a) : -1; };
});

}  // namespace
