// `slambot eval`: APE and RPE of an estimated trajectory against a reference, with evo's
// definitions (docs/eval.md), so other SLAM systems can be scored on slambot's truth.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "cli_common.hpp"
#include "sim/eval/evaluate.hpp"
#include "sim/output_dir.hpp"

namespace {

struct EvalArgs {
  std::string ref, est, json;
  std::string format = "tum";
  std::string ref_format, est_format;  // empty: --format
  std::string align = "none";
  std::string delta_unit = "f";
  double delta = 1.0;
  double t_max_diff = 0.01;
  double t_offset = 0.0;
  bool pairs_from_reference = false;
};

bool readTrajectory(const std::string& path, const std::string& format, sim::eval::Trajectory* out) {
  sim::eval::ReadError err;
  const bool ok = format == "kitti"     ? sim::eval::readKitti(path, out, &err)
                  : format == "kitti_t" ? sim::eval::readKittiTimed(path, out, &err)
                                        : sim::eval::readTum(path, out, &err);
  if (!ok) std::cerr << err.str() << "\n";
  return ok;
}

int runEval(const EvalArgs& a) {
  sim::eval::EvalOptions opt;
  opt.align = a.align == "se3"    ? sim::eval::AlignmentType::kSE3
              : a.align == "sim3" ? sim::eval::AlignmentType::kSim3
                                  : sim::eval::AlignmentType::kNone;
  opt.association.max_diff = a.t_max_diff;
  opt.association.offset = a.t_offset;
  opt.rpe.delta = a.delta;
  opt.rpe.unit = a.delta_unit == "m" ? sim::eval::DeltaUnit::kMeters : sim::eval::DeltaUnit::kFrames;
  opt.rpe.pairs_from_reference = a.pairs_from_reference;
  if (!(a.delta > 0.0) || (opt.rpe.unit == sim::eval::DeltaUnit::kFrames && a.delta != std::floor(a.delta))) {
    std::ostringstream found;
    found << a.delta;
    throw std::invalid_argument(
        "--delta: expected a positive number (a whole number of frames with --delta-unit f), found " + found.str());
  }

  sim::eval::Trajectory ref, est;
  const std::string ref_format = a.ref_format.empty() ? a.format : a.ref_format;
  const std::string est_format = a.est_format.empty() ? a.format : a.est_format;
  if (!readTrajectory(a.ref, ref_format, &ref)) return cli::kExitBadInput;
  if (!readTrajectory(a.est, est_format, &est)) return cli::kExitBadInput;
  if (ref.hasTimestamps() != est.hasTimestamps())
    throw std::invalid_argument("--ref is " + ref_format + " and --est is " + est_format +
                                ": one has timestamps and the other not, so they cannot be associated (by time needs "
                                "tum or kitti_t for both, by index kitti for both)");

  std::string error;
  const auto rep = sim::eval::evaluate(ref, est, opt, &error);
  if (!rep) throw std::invalid_argument(a.ref + " vs " + a.est + ": " + error);

  std::printf("reference   %s (%zu poses)\n", a.ref.c_str(), rep->ref_poses);
  std::printf("estimate    %s (%zu poses)\n", a.est.c_str(), rep->est_poses);
  if (ref.hasTimestamps())
    std::printf("associated  %zu poses (max. time difference %g s, offset %g s)\n", rep->association.size(),
                a.t_max_diff, a.t_offset);
  else
    std::printf("associated  %zu poses (by index)\n", rep->association.size());
  const auto& S = rep->alignment;
  if (opt.align == sim::eval::AlignmentType::kNone) {
    std::printf("alignment   none\n");
  } else {
    std::printf("alignment   %s (Umeyama), scale %.9g\n", sim::eval::alignmentName(opt.align), S.scale);
    for (int r = 0; r < 3; ++r)
      std::printf("            [% .8f % .8f % .8f]   t % .6f\n", S.R(r, 0), S.R(r, 1), S.R(r, 2), S.t(r));
  }
  std::printf("RPE pairs   %zu (delta %g %s, consecutive, pairs chosen on the %s)\n", rep->rpe_result.pairs.size(),
              a.delta, a.delta_unit == "m" ? "m" : "frames", a.pairs_from_reference ? "reference" : "estimate");
  std::printf("\n%-8s %14s %14s %14s %14s\n", "", "APE [m]", "APE [deg]", "RPE [m]", "RPE [deg]");
  const auto row = [](const char* name, double ape, double ape_deg, double rpe, double rpe_deg) {
    std::printf("%-8s %14.6f %14.6f %14.6f %14.6f\n", name, ape, ape_deg, rpe, rpe_deg);
  };
  const auto &A = rep->ape, &Ar = rep->ape_rotation, &P = rep->rpe, &Pr = rep->rpe_rotation;
  row("rmse", A.rmse, Ar.rmse, P.rmse, Pr.rmse);
  row("mean", A.mean, Ar.mean, P.mean, Pr.mean);
  row("median", A.median, Ar.median, P.median, Pr.median);
  row("std", A.std, Ar.std, P.std, Pr.std);
  row("min", A.min, Ar.min, P.min, Pr.min);
  row("max", A.max, Ar.max, P.max, Pr.max);
  row("sse", A.sse, Ar.sse, P.sse, Pr.sse);
  std::printf("%-8s %14zu %14zu %14zu %14zu\n", "n", A.n, Ar.n, P.n, Pr.n);
  std::printf("\nfinal       APE %.6f m after %.3f m of reference path: drift %.3f %%\n", rep->final_error,
              rep->path_length, rep->final_drift_percent);

  if (!a.json.empty()) {
    nlohmann::json j = sim::eval::toJson(*rep);
    j["reference"] = a.ref;
    j["estimate"] = a.est;
    j["format"] = ref_format == est_format ? ref_format : "mixed";
    j["formats"] = {{"reference", ref_format}, {"estimate", est_format}};
    sim::writeFileAtomic(a.json, j.dump(2) + "\n");
    std::printf("written     %s\n", a.json.c_str());
  }
  return cli::kExitOk;
}

const cli::RegisterCommand kEval(60, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* c = app.add_subcommand("eval", "APE and RPE of an estimated trajectory against a reference (evo's definitions)");
  c->add_option("--ref", a->ref, "Reference (ground truth) trajectory file")->required();
  c->add_option("--est", a->est, "Estimated trajectory file")->required();
  c->add_option("--format", a->format,
                 "File format of both: tum (t tx ty tz qx qy qz qw), kitti (3x4 row-major) or kitti_t (time, then 3x4)")
      ->check(CLI::IsMember({"tum", "kitti", "kitti_t"}))
      ->capture_default_str();
  c->add_option("--ref-format", a->ref_format, "Format of --ref only (default: --format)")
      ->check(CLI::IsMember({"tum", "kitti", "kitti_t"}));
  c->add_option("--est-format", a->est_format, "Format of --est only (default: --format)")
      ->check(CLI::IsMember({"tum", "kitti", "kitti_t"}));
  c->add_option("--align", a->align, "Align the estimate onto the reference: none, se3 (evo -a), sim3 (evo -as)")
      ->check(CLI::IsMember({"none", "se3", "sim3"}))
      ->capture_default_str();
  c->add_option("--delta", a->delta, "RPE pair spacing")->capture_default_str();
  c->add_option("--delta-unit", a->delta_unit, "Unit of --delta: f (frames) or m (travelled path, metres)")
      ->check(CLI::IsMember({"f", "m"}))
      ->capture_default_str();
  c->add_option("--t-max-diff", a->t_max_diff, "TUM: largest time difference of associated poses [s]")
      ->check(cli::kNonNegativeReal)
      ->capture_default_str();
  c->add_option("--t-offset", a->t_offset, "TUM: offset added to the estimate's stamps [s]")->capture_default_str();
  c->add_flag("--pairs-from-reference", a->pairs_from_reference,
              "Choose RPE pairs on the reference instead of the estimate (evo --pairs_from_reference)");
  c->add_option("--json", a->json, "Write the figures as JSON to this file (atomically)");
  return [a, c]() { return *c ? runEval(*a) : -1; };
});

}  // namespace
