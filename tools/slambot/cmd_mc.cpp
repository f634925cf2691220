// `slambot mc` (a Monte Carlo batch, resumable, shardable; with --sweep one batch per value
// or grid point, sim/mc_sweep.hpp) and `slambot merge` (shards back into one batch). Formats
// and guarantees: docs/montecarlo.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <thread>

#include "cli_common.hpp"
#include "run_report.hpp"
#include "sim/mc_sweep.hpp"
#include "sim/montecarlo.hpp"
#include "sim/output_dir.hpp"
#include "sim/scoring/consistency.hpp"

namespace {

struct McArgs {
  std::string file, out, shard;
  std::vector<std::string> overrides, sweeps;
  int runs = 0;
  int jobs = 0;
  long long seed = -1;
  bool resume = false, force = false, no_plot = false, allow_large = false;
  bool fail_on_diverged = false, fail_on_inconsistent = false;
};

struct MergeArgs {
  std::vector<std::string> inputs;
  std::string out;
  bool force = false, allow_partial = false;
  bool fail_on_diverged = false, fail_on_inconsistent = false;
};

std::string num(const nlohmann::json& v, const char* fmt = "%.3f", double scale = 1.0) {
  if (v.is_null()) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v.get<double>() * scale);
  return b;
}

// "a/b" of two counts, or "n/a" when b is unknown.
std::string ofPlanned(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_null() || b.is_null()) return "n/a";
  return std::to_string(a.get<long long>()) + "/" + std::to_string(b.get<long long>());
}

void printRunList(const char* what, const nlohmann::json& list) {
  std::size_t listed = 0;
  for (const auto& d : list) {
    if (++listed > 10) {
      std::printf("              ... and %zu more (mc_summary.json lists all)\n", list.size() - 10);
      break;
    }
    std::printf("  %-11s run %d at frame %d: %s\n", what, d["run"].get<int>(), d["frame"].get<int>(),
                d["reason"].get<std::string>().c_str());
  }
}

// The batch table. Every figure has its coverage beside it (run-frames scored of planned),
// and a batch without a usable run prints no figure at all (issue 13, probe 6).
void printSummary(const nlohmann::json& j, const std::string& dir) {
  std::printf("batch         %s (hash %s, seed %llu, version %s), %d runs", j["scenario"].get<std::string>().c_str(),
              j["scenario_hash"].get<std::string>().c_str(), j["seed"].get<unsigned long long>(),
              j["version"].get<std::string>().c_str(), j["runs"].get<int>());
  if (!j["shard"].is_null())
    std::printf(", shard %d/%d (%d runs)", j["shard"]["index"].get<int>(), j["shard"]["count"].get<int>(),
                j["runs_planned"].get<int>());
  std::printf("\n");
  const int completed = j["completed"].get<int>();
  const auto& dv = j["diverged"];
  const auto& inc = j["inconsistent"];
  const auto& cov = j["coverage"];
  std::printf("runs          %d completed, %d diverged, %d inconsistent", completed, dv["count"].get<int>(),
              inc["count"].get<int>());
  if (!j["missing"].empty()) std::printf(", %zu missing", j["missing"].size());
  std::printf(" (health: docs/consistency.md sec. 5)\n");
  printRunList("diverged", dv["runs"]);
  printRunList("inconsistent", inc["runs"]);
  const std::string scored = ofPlanned(cov["run_frames_scored"], cov["run_frames_planned"]);
  std::printf("coverage      %s run-frames scored (%s), %d of %d planned runs healthy\n", scored.c_str(),
              cov["fraction_scored"].is_null() ? "n/a" : (num(cov["fraction_scored"], "%.1f", 100.0) + "%").c_str(),
              cov["runs_healthy"].get<int>(), cov["runs_planned"].get<int>());
  if (j["result"] != "ok") {
    if (completed == 0)
      std::printf("NO RESULT     no run completed: there is nothing to aggregate\n");
    else
      std::printf("NO RESULT     every completed run diverged (%s run-frames scored, all before the divergence):\n"
                  "              no figure of this batch describes the filter, so none is printed\n"
                  "              (mc_summary.json: \"result\": \"no_usable_runs\"; exit status 3)\n",
                  scored.c_str());
    std::printf("written       %s/ (anees.csv, mc_summary.json)\n", dir.c_str());
    return;
  }
  std::printf("              ANEES   95%% band (%d runs)   frames inside   inside frames 0-%d   run-frames scored\n",
              completed, sim::kEarlyFrames - 1);
  for (const char* name : {"pose", "position", "orientation"}) {
    const auto& a = j["anees"][name];
    const sim::ChiSquareBand b = sim::aneesBand(a["dof"].get<int>(), completed, j["confidence"].get<double>());
    std::printf("%-13s %7s   [%.3f, %.3f]         %-15s %-20s %s\n", name, num(a["pooled"]).c_str(), b.lower, b.upper,
                num(a["fraction_inside"]).c_str(), num(a["early"]["fraction_inside"]).c_str(),
                ofPlanned(a["values"], cov["run_frames_planned"]).c_str());
  }
  std::printf("landmark      %7s   (pooled over %lld values)\n", num(j["anees"]["landmark"]["pooled"]).c_str(),
              j["anees"]["landmark"]["values"].get<long long>());
  if (j["anees"].contains("tracker") && j["anees"]["tracker"]["values"].get<long long>() > 0) {
    const auto& t = j["anees"]["tracker"];
    std::printf("tracker       %7s   (6 dof, pooled over %lld values); frames in band %s, from frame %d on %s\n",
                num(t["pooled"]).c_str(), t["values"].get<long long>(), num(t["fraction_inside"]).c_str(),
                t["settled"]["first_frame"].get<int>(), num(t["settled"]["fraction_inside"]).c_str());
    std::printf("tracker RMSE  position %s m, velocity %s m/s\n", num(j["tracker_rmse"]["position_m"], "%.4f").c_str(),
                num(j["tracker_rmse"]["velocity_mps"], "%.4f").c_str());
  }
  if (j.contains("classification") && j["classification"].is_object() && j["classification"].contains("first"))
    cli::printClassification(j["classification"], j["classification"].value("runs", 0));
  std::printf("NIS per dof   %7s   (over %lld dof in %s run-frames)\n", num(j["nis"]["per_dof"]).c_str(),
              j["nis"]["dof"].get<long long>(), ofPlanned(j["nis"]["run_frames"], cov["run_frames_planned"]).c_str());
  std::printf("ANEES         pooled over runs and frames; 'frames inside': fraction of frames whose ANEES is in\n"
              "              its band for that frame's number of valid runs (anees.csv has them per frame)\n");
  if (j.contains("worst_run") && j["worst_run"].is_object())
    std::printf("worst run     %lld: mean pose NEES %.4g (a pooled ANEES in its band can hide such a run)\n",
                j["worst_run"]["run"].get<long long>(), j["worst_run"]["mean_nees_pose"].get<double>());
  std::printf("RMSE          position %s m, orientation %s deg (over %s run-frames)\n",
              num(j["rmse"]["position_m"], "%.4f").c_str(), num(j["rmse"]["orientation_rad"], "%.3f", 180.0 / M_PI).c_str(),
              ofPlanned(j["rmse"]["values"], cov["run_frames_planned"]).c_str());
  if (j["sim3_ate_rmse_m"]["runs"].get<int>() == 0 && j["sim3_ate_rmse_m"].contains("unavailable"))
    std::printf("Sim(3) ATE    n/a (%s)\n", j["sim3_ate_rmse_m"]["unavailable"].get<std::string>().c_str());
  else
    std::printf("Sim(3) ATE    %s m mean RMSE over %d of %d runs\n", num(j["sim3_ate_rmse_m"]["mean"], "%.4f").c_str(),
                j["sim3_ate_rmse_m"]["runs"].get<int>(), completed);
  if (!j["gauge"].is_null()) std::printf("gauge         %s\n", j["gauge"].get<std::string>().c_str());
  std::printf("written       %s/ (anees.csv, mc_summary.json)\n", dir.c_str());
}

// The exit status of a written batch: kExitNoResult without a usable run, or when a run
// fails the health criterion asked for; kExitOk otherwise. The reason goes to stderr.
int batchExitCode(const nlohmann::json& j, bool fail_on_diverged, bool fail_on_inconsistent, const char* verb) {
  const int diverged = j["diverged"]["count"].get<int>(), inconsistent = j["inconsistent"]["count"].get<int>();
  if (j["result"] != "ok") {
    std::fprintf(stderr, "slambot %s: no usable result (every completed run diverged): exit %d\n", verb,
                 cli::kExitNoResult);
    return cli::kExitNoResult;
  }
  if (fail_on_diverged && diverged > 0) {
    std::fprintf(stderr, "slambot %s: %d run%s diverged (--fail-on-diverged): exit %d\n", verb, diverged,
                 diverged == 1 ? "" : "s", cli::kExitNoResult);
    return cli::kExitNoResult;
  }
  if (fail_on_inconsistent && diverged + inconsistent > 0) {
    std::fprintf(stderr, "slambot %s: %d run%s diverged or inconsistent (--fail-on-inconsistent): exit %d\n", verb,
                 diverged + inconsistent, diverged + inconsistent == 1 ? "" : "s", cli::kExitNoResult);
    return cli::kExitNoResult;
  }
  return cli::kExitOk;
}

int jobsOrCores(int jobs) { return jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

// One line per grid point: its values and the figures of its batch (sweep.csv has them all).
void printSweepTable(const sim::McSweepOptions& o, const sim::McSweepOutcome& r) {
  std::vector<std::size_t> width;
  for (std::size_t k = 0; k < o.axes.size(); ++k) {
    width.push_back(o.axes[k].key.size());
    for (const std::string& v : o.axes[k].values) width[k] = std::max(width[k], v.size());
  }
  std::printf("point ");
  for (std::size_t k = 0; k < o.axes.size(); ++k) std::printf(" %-*s", static_cast<int>(width[k]), o.axes[k].key.c_str());
  std::printf("  diverged  pose ANEES [95%% band]     in band  RMSE pos [m]  rot [deg]  tracker ANEES  false alarms [95%%]\n");
  for (const sim::McSweepRow& row : r.rows) {
    const nlohmann::json& f = row.figures;
    std::printf("%-5zu ", row.point);
    for (std::size_t k = 0; k < row.values.size(); ++k)
      std::printf(" %-*s", static_cast<int>(width[k]), row.values[k].c_str());
    const std::string band = "[" + num(f["pose_lower"]) + ", " + num(f["pose_upper"]) + "]";
    const std::string fa = f["false_alarm_rate"].is_null()
                               ? "n/a"
                               : num(f["false_alarm_rate"], "%.4f") + " [" + num(f["false_alarm_lower"], "%.4f") + ", " +
                                     num(f["false_alarm_upper"], "%.4f") + "]";
    std::printf("  %3s/%-4s  %9s %-16s  %-7s  %-12s  %-9s  %-13s  %s\n", num(f["diverged"], "%.0f").c_str(),
                num(f["runs"], "%.0f").c_str(), num(f["anees_pose"]).c_str(), band.c_str(),
                num(f["pose_fraction_inside"]).c_str(), num(f["rmse_position_m"], "%.4f").c_str(),
                num(f["rmse_orientation_rad"], "%.3f", 180.0 / M_PI).c_str(), num(f["anees_tracker"]).c_str(),
                fa.c_str());
  }
}

int runMcSweep(const McArgs& a) {
  if (!a.shard.empty())
    throw std::invalid_argument("--shard and --sweep exclude each other (run a grid point as its own batch with "
                                "--set to shard it)");
  sim::McSweepOptions o;
  o.scenario_file = a.file;
  o.overrides = a.overrides;
  for (const std::string& text : a.sweeps) o.axes.push_back(sim::parseSweepAxis(text));
  o.seed = a.seed;
  o.runs = a.runs;
  o.jobs = jobsOrCores(a.jobs);
  o.resume = a.resume;
  o.force = a.force;
  const sim::McSweepPlan plan = sim::planMcSweep(o);  // every value is loaded before anything runs
  if (!plan.ok()) {
    for (const sim::McSweepInvalid& bad : plan.invalid) {
      for (const sim::Diagnostic& d : bad.errors) std::cerr << sim::formatDiagnostic(d) << "\n";
      std::cerr << "slambot mc: " << bad.what << " is not valid (above)\n";
    }
    std::cerr << a.file << ": nothing run, nothing written\n";
    return cli::kExitBadInput;
  }
  // The points run one after another: the largest one's memory, every point's output.
  sim::ResourceEstimate need;
  for (const sim::McSweepPoint& p : plan.points) {
    const sim::ResourceEstimate e = sim::estimateBatch(p.scenario, o.runs, o.jobs);
    if (e.memory_bytes > need.memory_bytes) need.memory_bytes = e.memory_bytes, need.basis = e.basis;
    need.output_bytes += e.output_bytes;
  }
  need.basis = std::to_string(plan.points.size()) + " points, the largest " + need.basis;
  cli::checkResources("this sweep", need, a.allow_large);
  const std::string name = plan.points.front().scenario.name;
  o.out = a.out.empty() ? "out/mc_sweep_" + name : a.out;
  std::string shape;
  for (const sim::SweepAxis& ax : o.axes)
    shape += (shape.empty() ? "" : " x ") + ax.key + " (" + std::to_string(ax.values.size()) + ")";
  std::printf("sweep         %s: %zu point%s of %d runs of %s\n", shape.c_str(), plan.points.size(),
              plan.points.size() == 1 ? "" : "s", o.runs, name.c_str());
  std::unique_ptr<cli::Progress> bar;
  std::size_t bar_point = plan.points.size();
  o.progress = [&](const sim::McSweepProgress& p) {
    if (p.point != bar_point) {
      bar = std::make_unique<cli::Progress>("mc sweep " + name + ": point " + std::to_string(p.point + 1) + "/" +
                                            std::to_string(p.points) + ", run");
      bar_point = p.point;
    }
    (*bar)(p.batch.done - p.batch.skipped, p.batch.total - p.batch.skipped,
           "diverged " + std::to_string(p.batch.diverged) +
               (p.batch.skipped ? ", " + std::to_string(p.batch.skipped) + " found complete" : ""));
  };
  o.on_damaged = [](const std::string& point, int run, const std::string& problem) {
    std::cerr << "slambot mc: " << point << ": run " << run << " is damaged, running it again: " << problem << "\n";
  };
  const auto t0 = std::chrono::steady_clock::now();
  const sim::McSweepOutcome r = sim::runMcSweep(plan, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printSweepTable(o, r);
  int ran = 0, skipped = 0;
  for (const sim::BatchOutcome& b : r.batches) ran += b.ran, skipped += b.skipped;
  std::printf("ANEES         pooled pose ANEES over runs and frames, with the 95%% band of one frame's ANEES over\n"
              "              the runs; 'in band': fraction of frames inside it (each point's anees.csv has them)\n");
  std::printf("time          %.1f s for %d runs (%d found complete): %.1f runs/min with %d jobs\n", secs, ran, skipped,
              secs > 0 ? 60.0 * ran / secs : 0.0, o.jobs);
  std::printf("written       %s/ (sweep.csv, sweep.json, point_*/ batch folders)\n", o.out.c_str());
  const int plotted = a.no_plot ? cli::kExitOk : cli::plotFolder(o.out, "");
  if (plotted != cli::kExitOk) return plotted;
  // A point whose runs all diverged is a finding of a sweep (where the filter breaks), not a
  // failure of it: only the --fail-on flags make a sweep exit 3.
  int diverged = 0, inconsistent = 0;
  for (const sim::BatchOutcome& b : r.batches)
    diverged += b.summary["diverged"]["count"].get<int>(), inconsistent += b.summary["inconsistent"]["count"].get<int>();
  if ((a.fail_on_diverged && diverged > 0) || (a.fail_on_inconsistent && diverged + inconsistent > 0)) {
    std::fprintf(stderr, "slambot mc: %d runs diverged, %d inconsistent over the sweep (%s): exit %d\n", diverged,
                 inconsistent, a.fail_on_diverged && diverged > 0 ? "--fail-on-diverged" : "--fail-on-inconsistent",
                 cli::kExitNoResult);
    return cli::kExitNoResult;
  }
  return cli::kExitOk;
}

int runMc(const McArgs& a) {
  if (!a.sweeps.empty()) return runMcSweep(a);
  if (a.no_plot) throw std::invalid_argument("--no-plot goes with --sweep (a batch is plotted with `slambot plot DIR`)");
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s)) return cli::kExitBadInput;
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  sim::BatchOptions o;
  o.out = a.out.empty() ? "out/mc_" + s.name : a.out;
  o.runs = a.runs;
  o.jobs = jobsOrCores(a.jobs);
  o.resume = a.resume;
  o.force = a.force;
  o.overrides = a.overrides;
  cli::Progress progress("mc " + s.name + ": run");
  o.progress = [&](const sim::BatchProgress& p) {
    // Counted over the runs of this call, so that the ETA is not skewed by resumed runs.
    progress(p.done - p.skipped, p.total - p.skipped,
             "diverged " + std::to_string(p.diverged) +
                 (p.skipped ? ", " + std::to_string(p.skipped) + " found complete" : ""));
  };
  o.on_damaged = [](int run, const std::string& problem) {
    std::cerr << "slambot mc: run " << run << " is damaged, running it again: " << problem << "\n";
  };
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.shard.empty()) o.shard = sim::parseShard(a.shard);
  // A shard writes only its own runs: r % n == i for r < N.
  const int planned = o.shard.whole() ? o.runs : (o.runs - o.shard.index + o.shard.count - 1) / o.shard.count;
  cli::checkResources("this batch", sim::estimateBatch(s, planned, o.jobs), a.allow_large);
  const sim::BatchOutcome r = sim::runBatch(s, o);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printSummary(r.summary, o.out);
  std::printf("time          %.1f s for %d runs (%d found complete): %.1f runs/min with %d jobs\n", secs, r.ran,
              r.skipped, secs > 0 ? 60.0 * r.ran / secs : 0.0, o.jobs);
  return batchExitCode(r.summary, a.fail_on_diverged, a.fail_on_inconsistent, "mc");
}

int runMerge(const MergeArgs& a) {
  sim::MergeOptions o;
  o.inputs = a.inputs;
  o.out = a.out;
  o.overwrite = a.force;
  o.allow_partial = a.allow_partial;
  const nlohmann::json j = sim::mergeBatches(o);
  printSummary(j, a.out);
  return batchExitCode(j, a.fail_on_diverged, a.fail_on_inconsistent, "merge");
}

const cli::RegisterCommand kMc(40, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<McArgs>();
  CLI::App* c = app.add_subcommand("mc", "Monte Carlo batch: N runs of a scenario, ANEES with chi-square bands");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--runs", a->runs, "Number of runs N of the whole batch (run indices 0..N-1)")
      ->required()
      ->check(cli::kPositiveCount);
  c->add_option("--out", a->out, "Batch folder (default out/mc_<scenario name>, with --sweep out/mc_sweep_<name>)")
      ->check(cli::kFolderName);
  c->add_option("--jobs", a->jobs, "Worker threads (default: the number of cores); results do not depend on it")
      ->check(cli::kPositiveCount);
  c->add_flag("--resume", a->resume,
              "Continue the batch in --out (with --sweep: every point's batch), skipping runs whose folder is complete");
  c->add_option("--shard", a->shard, "Do only shard i of n: the runs r with r % n == i (e.g. 3/10)");
  c->add_option("--seed", a->seed, "Seed replacing the scenario's seed")->check(cli::kSeedRange);
  c->add_option("--set", a->overrides, "Override a value: key.path=value (repeatable)");
  c->add_flag("--force", a->force, "Replace an existing batch folder");
  c->add_option("--sweep", a->sweeps,
                "key.path=v1,v2,...: one batch per value, sweep.csv across them; repeat for a grid of several keys");
  c->add_flag("--no-plot", a->no_plot, "With --sweep: write the CSV and JSON files only, no sweep.png");
  c->add_flag("--allow-large", a->allow_large, "Start even when the estimated memory or output is above the thresholds");
  c->add_flag("--fail-on-diverged", a->fail_on_diverged,
              "Exit 3 if any run diverged (without it: only if every completed run diverged)");
  c->add_flag("--fail-on-inconsistent", a->fail_on_inconsistent,
              "Exit 3 if any run diverged or its estimator's innovation health check found it inconsistent");
  return [a, c]() { return *c ? runMc(*a) : -1; };
});

const cli::RegisterCommand kMerge(50, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<MergeArgs>();
  CLI::App* c = app.add_subcommand("merge", "Merge shards of a Monte Carlo batch into one batch folder");
  c->add_option("dirs", a->inputs, "Shard (or batch) folders")->required();
  c->add_option("--out", a->out, "Merged batch folder (must not exist unless --force)")
      ->required()
      ->check(cli::kFolderName);
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  c->add_flag("--allow-partial", a->allow_partial, "Merge even if some runs of 0..N-1 are missing (listed)");
  c->add_flag("--fail-on-diverged", a->fail_on_diverged, "Exit 3 if any run diverged (as for mc)");
  c->add_flag("--fail-on-inconsistent", a->fail_on_inconsistent, "Exit 3 if any run diverged or was inconsistent (as for mc)");
  return [a, c]() { return *c ? runMerge(*a) : -1; };
});

}  // namespace
