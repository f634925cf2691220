// `slambot observe`: the observability study of bearing-only tracking along one moving
// feature (sim/observe.hpp), optionally with Monte Carlo runs of the trackers and a sweep of
// one scenario value. Files: docs/output-formats.md; the math: docs/observability.md.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include "cli_common.hpp"
#include "sim/observe.hpp"
#include "sim/output_dir.hpp"
#include "sim/planar/planar_observe.hpp"
#include "sim/simulate_output.hpp"
#include "sim/sweep_axis.hpp"

namespace {

struct ObserveArgs {
  std::string file, out, sweep;
  std::vector<std::string> overrides;
  int runs = 0, jobs = 0, feature = -1;
  long long seed = -1;  ///< replaces the scenario's seed when >= 0
  double rank_tolerance = sim::kSimulatedTruthRankTolerance;
  bool rank_tolerance_given = false;
  double from = 0.0;  ///< planar: first window's start [s]
  int window = 0;     ///< planar: frames per window (0: one window)
  bool force = false, no_plot = false;
};

std::string num(const nlohmann::json& v, const char* fmt = "%.4g") {
  if (v.is_null()) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v.get<double>());
  return b;
}

void printSummary(const nlohmann::json& j) {
  std::printf("feature       %d on object %d, first seen at frame %d, visible in %d frames\n", j["feature"].get<int>(),
              j["object"].get<int>(), j["first_frame"].get<int>(), j["frames_visible"].get<int>());
  const auto& rk = j["rank"];
  if (!rk["min"].is_null())
    std::printf("rank          %d to %d of 7 over %d frames (from %d bearings on, tolerance %g; 6 = observable)\n",
                rk["min"].get<int>(), rk["max"].get<int>(), rk["frames"].get<int>(), rk["from_bearings"].get<int>(),
                rk["tolerance"].get<double>());
  if (j.contains("final")) {
    const auto& f = j["final"];
    std::printf("final         frame %d: rank %d, index %s, PCRB position %s m, velocity %s m/s\n",
                f["frame"].get<int>(), f["rank"].get<int>(), num(f["index"]).c_str(),
                num(f["pcrb_position_m"]).c_str(), num(f["pcrb_velocity_mps"]).c_str());
  }
  if (!j["tracker"].is_null()) {
    const auto& t = j["tracker"];
    std::printf("tracker       %d runs at frame %d: RMSE position %s m, velocity %s m/s; efficiency %s, %s; ANEES %s\n",
                t["runs_scored"].get<int>(), t["frame"].get<int>(), num(t["rmse_position_m"]).c_str(),
                num(t["rmse_velocity_mps"]).c_str(), num(t["efficiency_position"], "%.3f").c_str(),
                num(t["efficiency_velocity"], "%.3f").c_str(), num(t["anees"], "%.2f").c_str());
    if (t.contains("efficiency_note"))
      std::printf("efficiency    %s\n", t["efficiency_note"].get<std::string>().c_str());
    const auto& cv = j["converge"];
    std::printf("converge      %d of %zu runs, median %s frames, 90%% within %s (%s)\n", cv["runs_converged"].get<int>(),
                cv["runs"].get<std::size_t>(), num(cv["median_frames"], "%.0f").c_str(),
                num(cv["p90_frames"], "%.0f").c_str(), cv["criterion"].get<std::string>().c_str());
    std::printf("ANEES         inside its 95%% band in %s of the %d frames from the track's 10th on\n",
                num(t["anees_settled"]["fraction_inside"], "%.3f").c_str(), t["anees_settled"]["frames"].get<int>());
  }
}

int observeOne(const ObserveArgs& a, const std::vector<std::string>& overrides, const std::string& out,
               nlohmann::json* summary) {
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, overrides, &s)) return cli::kExitBadInput;
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  sim::ObserveOptions o;
  o.runs = a.runs;
  o.jobs = a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  o.feature = a.feature;
  o.observability.rank_tolerance = a.rank_tolerance;
  cli::Progress progress("observe " + s.name + ": run");
  o.progress = [&](int d, int n) { progress(d, n); };
  sim::checkOutputTarget(out, a.force);  // before the runs, not after them
  const sim::ObserveResult r = sim::observeScenario(s, o);
  sim::writeObserveDirectory(s, r, out, a.force);
  *summary = sim::observeSummary(s, r);
  return cli::kExitOk;
}

// A planar robot scenario: the linearised EKF-SLAM's observability in windows of run 0
// (sim/planar/planar_observe.hpp).
int observePlanarScenario(const ObserveArgs& a, sim::Scenario s, const std::string& out) {
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  if (a.runs > 0 || a.feature >= 0 || !a.sweep.empty()) {
    std::cerr << "slambot observe: --runs, --feature and --sweep are for bearing-only tracking; a planar robot "
                 "scenario takes --from, --window and --rank-tolerance\n";
    return cli::kExitBadInput;
  }
  sim::PlanarObserveOptions o;
  o.from = a.from;
  o.window = a.window;
  o.tolerance = a.rank_tolerance_given ? a.rank_tolerance : 1e-9;
  sim::checkOutputTarget(out, a.force);
  sim::PlanarObserveResult r;
  try {
    r = sim::observePlanar(s, o);
  } catch (const std::invalid_argument& e) {
    std::cerr << "slambot observe: " << e.what() << "\n";
    return cli::kExitBadInput;
  }
  sim::writePlanarObserveDirectory(s, r, out, a.force);
  const nlohmann::json j = sim::planarObserveSummary(s, r);
  std::printf("estimator     %s, %zu windows, relative tolerance %g\n", r.estimator.c_str(), r.windows.size(), r.tolerance);
  if (!j["unobservable"]["min"].is_null())
    std::printf("unobservable  %d to %d directions (the true system: 3)\n", j["unobservable"]["min"].get<int>(),
                j["unobservable"]["max"].get<int>());
  std::printf("written       %s/ (observe.csv, observe_summary.json)\n", out.c_str());
  return cli::kExitOk;
}

int runObserve(const ObserveArgs& a) {
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s)) return cli::kExitBadInput;
  const std::string out = a.out.empty() ? "out/observe_" + s.name : a.out;
  if (s.planar) return observePlanarScenario(a, s, out);
  if (a.sweep.empty()) {
    nlohmann::json j;
    if (const int rc = observeOne(a, a.overrides, out, &j); rc != cli::kExitOk) return rc;
    printSummary(j);
    std::printf("written       %s/ (observe.csv, observe_summary.json)\n", out.c_str());
    return a.no_plot ? cli::kExitOk : cli::plotFolder(out, "");
  }
  const sim::SweepAxis axis = sim::parseSweepAxis(a.sweep);
  const std::string& key = axis.key;
  const std::vector<std::string>& values = axis.values;
  // Every value is validated before anything runs.
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::vector<std::string> ov = a.overrides;
    ov.push_back(axis.override(i));
    sim::Scenario check;
    if (!cli::loadOrReport(a.file, ov, &check)) {
      std::cerr << "slambot observe: --sweep value '" << values[i] << "' of " << key << " is not valid (above)\n";
      return cli::kExitBadInput;
    }
  }
  {
    sim::StagedDirectory dir(out, a.force);
    nlohmann::json rows = nlohmann::json::array();
    std::string csv =
        "value,feature,frames_visible,rank_min,rank_max,final_rank,final_index,final_null_angle,pcrb_position,"
        "pcrb_velocity,runs_scored,rmse_position,rmse_velocity,efficiency_position,efficiency_velocity,"
        "anees_fraction_inside,converge_median_frames,runs_converged\n";
    auto f = [](const nlohmann::json& v) {
      if (v.is_null()) return std::string("nan");
      char b[40];
      std::snprintf(b, sizeof b, "%.17g", v.get<double>());
      return std::string(b);
    };
    for (std::size_t i = 0; i < values.size(); ++i) {
      std::vector<std::string> ov = a.overrides;
      ov.push_back(key + "=" + values[i]);
      char sub[32];
      std::snprintf(sub, sizeof sub, "value_%02zu", i);
      std::printf("sweep         %s = %s\n", key.c_str(), values[i].c_str());
      nlohmann::json j;
      ObserveArgs one = a;
      one.force = true;  // inside the staging folder
      if (const int rc = observeOne(one, ov, dir.file(sub), &j); rc != cli::kExitOk) return rc;
      printSummary(j);
      j["sweep"] = {{"key", key}, {"value", values[i]}, {"folder", sub}};
      rows.push_back(j);
      const nlohmann::json& fin = j.contains("final") ? j["final"] : nlohmann::json::object();
      const nlohmann::json& tr = j["tracker"];
      auto get = [](const nlohmann::json& o, const char* k) { return o.is_object() && o.contains(k) ? o[k] : nlohmann::json(nullptr); };
      csv += values[i] + "," + std::to_string(j["feature"].get<int>()) + "," +
             std::to_string(j["frames_visible"].get<int>()) + "," + f(j["rank"]["min"]) + "," + f(j["rank"]["max"]) +
             "," + f(get(fin, "rank")) + "," + f(get(fin, "index")) + "," + f(get(fin, "null_angle_rad")) + "," +
             f(get(fin, "pcrb_position_m")) + "," + f(get(fin, "pcrb_velocity_mps")) + "," +
             f(get(tr, "runs_scored")) + "," + f(get(tr, "rmse_position_m")) + "," + f(get(tr, "rmse_velocity_mps")) +
             "," + f(get(tr, "efficiency_position")) + "," + f(get(tr, "efficiency_velocity")) + "," +
             f(tr.is_object() ? tr["anees_settled"]["fraction_inside"] : nlohmann::json(nullptr)) + "," +
             f(j["converge"]["median_frames"]) + "," + f(j["converge"]["runs_converged"]) + "\n";
    }
    sim::writeFileAtomic(dir.file("sweep.csv"), csv);
    sim::writeFileAtomic(dir.file("sweep.json"),
                         nlohmann::json({{"scenario", s.name}, {"key", key}, {"values", values}, {"rows", rows},
                                         {"version", sim::versionString()}})
                                 .dump(2) +
                             "\n");
    dir.commit();
  }
  std::printf("written       %s/ (sweep.csv, sweep.json, value_*/)\n", out.c_str());
  if (a.no_plot) return cli::kExitOk;
  // The sweep's plot, then each value's own observe.png.
  if (const int rc = cli::plotFolder(out, ""); rc != cli::kExitOk) return rc;
  for (std::size_t i = 0; i < values.size(); ++i) {
    char sub[32];
    std::snprintf(sub, sizeof sub, "value_%02zu", i);
    if (const int rc = cli::plotFolder(out + "/" + sub, ""); rc != cli::kExitOk) return rc;
  }
  return cli::kExitOk;
}

const cli::RegisterCommand kObserve(45, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<ObserveArgs>();
  CLI::App* c = app.add_subcommand(
      "observe", "Observability of bearing-only tracking along a moving feature: rank, index, PCRB, tracker errors");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--runs", a->runs, "Monte Carlo runs of the scenario's trackers (0: truth-only analysis)")
      ->check(cli::kCount);
  c->add_option("--jobs", a->jobs, "Worker threads for the runs (default: the number of cores)")
      ->check(cli::kPositiveCount);
  c->add_option("--feature", a->feature, "Moving feature id (default: the one seen in most frames of run 0)")
      ->check(cli::kCount);
  c->add_option("--rank-tolerance", a->rank_tolerance,
                 "Count singular values above this fraction of the largest (default 1e-5, for Box2D-moved targets)")
      ->check(cli::kPositiveReal)
      ->each([a](const std::string&) { a->rank_tolerance_given = true; });
  c->add_option("--from", a->from, "Planar robot: time of the first window's first scan [s] (default 0)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--window", a->window, "Planar robot: scans per window (default 0: one window to the end)")
      ->check(cli::kCount);
  c->add_option("--seed", a->seed, "Seed replacing the scenario's seed")->check(cli::kSeedRange);
  c->add_option("--sweep", a->sweep, "key.path=v1,v2,...: one study per value, and sweep.csv across them");
  c->add_option("--set", a->overrides, "Override a scenario value, key.path=value (repeatable)");
  c->add_option("--out", a->out, "Output folder (default out/observe_<scenario name>)")->check(cli::kFolderName);
  c->add_flag("--force", a->force, "Replace an existing output folder");
  c->add_flag("--no-plot", a->no_plot, "Write the CSV and JSON files only");
  return [a, c]() { return *c ? runObserve(*a) : -1; };
});

}  // namespace
