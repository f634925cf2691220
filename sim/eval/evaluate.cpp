#include "sim/eval/evaluate.hpp"

#include <cmath>
#include <numeric>

namespace sim::eval {

std::optional<EvalReport> evaluate(const Trajectory& ref, const Trajectory& est, const EvalOptions& opt,
                                   std::string* error) {
  std::string ignored;
  if (error == nullptr) error = &ignored;
  EvalReport rep;
  rep.ref_poses = ref.size();
  rep.est_poses = est.size();
  rep.align = opt.align;
  rep.rpe_options = opt.rpe;

  if (ref.hasTimestamps() && est.hasTimestamps()) {
    rep.association = associate(ref.t, est.t, opt.association);
    if (rep.association.size() == 0) {
      *error = "no matching timestamps between reference and estimate with max. time difference " +
               std::to_string(opt.association.max_diff) + " s and offset " + std::to_string(opt.association.offset) +
               " s";
      return std::nullopt;
    }
  } else {
    if (ref.size() != est.size()) {
      *error = "trajectories without timestamps are associated by index and must have as many poses: reference " +
               std::to_string(ref.size()) + ", estimate " + std::to_string(est.size());
      return std::nullopt;
    }
    rep.association.ref_index.resize(ref.size());
    std::iota(rep.association.ref_index.begin(), rep.association.ref_index.end(), std::size_t{0});
    rep.association.est_index = rep.association.ref_index;
  }
  const Trajectory r = select(ref, rep.association.ref_index);
  Trajectory e = select(est, rep.association.est_index);

  if (opt.align != AlignmentType::kNone) {
    const auto S = umeyamaAlignment(positions(e), positions(r), opt.align == AlignmentType::kSim3);
    if (!S) {
      *error = "alignment impossible: the " + std::to_string(e.size()) +
               " associated positions are degenerate (coincident or on a line)";
      return std::nullopt;
    }
    rep.alignment = *S;
    applySimilarity(rep.alignment, &e);
  }

  rep.ape_errors = apeTranslation(r, e);
  rep.ape = computeStatistics(rep.ape_errors);
  rep.ape_rotation_errors = apeRotationDeg(r, e);
  rep.ape_rotation = computeStatistics(rep.ape_rotation_errors);
  for (std::size_t i = 1; i < r.size(); ++i) rep.path_length += (r.poses[i].t - r.poses[i - 1].t).norm();
  rep.final_error = rep.ape_errors.empty() ? 0.0 : rep.ape_errors.back();
  rep.final_drift_percent = rep.path_length > 0.0 ? 100.0 * rep.final_error / rep.path_length : 0.0;

  rep.rpe_result = rpeTranslation(r, e, opt.rpe);
  if (rep.rpe_result.pairs.empty()) {
    *error = "RPE: delta " + std::to_string(opt.rpe.delta) +
             (opt.rpe.unit == DeltaUnit::kFrames ? " frames" : " m") + " gives no pose pair among " +
             std::to_string(e.size()) + " associated poses; use a smaller delta";
    return std::nullopt;
  }
  rep.rpe = computeStatistics(rep.rpe_result.errors);
  rep.rpe_rotation = computeStatistics(rep.rpe_result.rotation_errors_deg);
  return rep;
}

namespace {

nlohmann::json statsJson(const ErrorStatistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"n", s.n}};
}

}  // namespace

nlohmann::json toJson(const EvalReport& rep) {
  nlohmann::json j;
  j["ape"] = statsJson(rep.ape);
  j["ape"]["pose_relation"] = "translation_part";
  j["rpe"] = statsJson(rep.rpe);
  j["rpe"]["pose_relation"] = "translation_part";
  j["rpe"]["delta"] = rep.rpe_options.delta;
  j["rpe"]["delta_unit"] = rep.rpe_options.unit == DeltaUnit::kFrames ? "f" : "m";
  j["rpe"]["pairs_from"] = rep.rpe_options.pairs_from_reference ? "reference" : "estimate";
  j["ape_rotation"] = statsJson(rep.ape_rotation);
  j["ape_rotation"]["pose_relation"] = "angle_deg";
  j["rpe_rotation"] = statsJson(rep.rpe_rotation);
  j["rpe_rotation"]["pose_relation"] = "angle_deg";
  for (const char* k : {"delta", "delta_unit", "pairs_from"}) j["rpe_rotation"][k] = j["rpe"][k];
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) R.push_back({rep.alignment.R(r, 0), rep.alignment.R(r, 1), rep.alignment.R(r, 2)});
  j["alignment"] = {{"type", alignmentName(rep.align)},
                    {"scale", rep.alignment.scale},
                    {"rotation", R},
                    {"translation", {rep.alignment.t(0), rep.alignment.t(1), rep.alignment.t(2)}}};
  j["pairs"] = {{"reference_poses", rep.ref_poses},
                {"estimate_poses", rep.est_poses},
                {"associated", rep.association.size()},
                {"rpe", rep.rpe_result.pairs.size()}};
  j["final"] = {{"error_m", rep.final_error},
                {"path_length_m", rep.path_length},
                {"drift_percent", rep.final_drift_percent}};
  return j;
}

}  // namespace sim::eval
