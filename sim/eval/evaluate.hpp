// One evaluation of an estimated trajectory against a reference, as `slambot eval` runs it:
// associate (TUM: by timestamp; KITTI: by index), align, APE and RPE (translation parts and
// rotation angles), their statistics and a JSON report. evo's evo_ape/evo_rpe steps in the same order.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "sim/eval/alignment.hpp"
#include "sim/eval/association.hpp"
#include "sim/eval/metrics.hpp"

namespace sim::eval {

struct EvalOptions {
  AlignmentType align = AlignmentType::kNone;  ///< none, se3 (evo -a) or sim3 (evo -as)
  AssociationOptions association;              ///< used when both trajectories have stamps
  RpeOptions rpe;                              ///< RPE pair spacing
};

struct EvalReport {
  std::size_t ref_poses = 0;   ///< poses read from the reference
  std::size_t est_poses = 0;   ///< poses read from the estimate
  Association association;     ///< matched (ref, est) indices
  AlignmentType align = AlignmentType::kNone;
  Similarity3 alignment;       ///< applied to the estimate (identity for none)
  std::vector<double> ape_errors;
  ErrorStatistics ape;                   ///< translation part [m]
  std::vector<double> ape_rotation_errors;  ///< angle of R_ref^T R_est per pose [deg]
  ErrorStatistics ape_rotation;          ///< [deg]
  RpeResult rpe_result;
  ErrorStatistics rpe;                   ///< translation part [m]
  ErrorStatistics rpe_rotation;          ///< angle of rot(E_ij) [deg], the same pairs
  RpeOptions rpe_options;
  /// Length of the associated reference path (sum of its consecutive position steps) [m].
  double path_length = 0.0;
  /// APE of the last associated pose [m], and as a percentage of path_length: the "final
  /// drift" of odometry papers (0 when the path has no length).
  double final_error = 0.0;
  double final_drift_percent = 0.0;
};

/// Runs the evaluation. On bad data (no associated poses, KITTI files of different lengths,
/// degenerate alignment, no RPE pair for the delta) returns empty and sets `error` (if given).
std::optional<EvalReport> evaluate(const Trajectory& ref, const Trajectory& est, const EvalOptions& opt,
                                   std::string* error);

/// {"ape": {...}, "rpe": {...}, "ape_rotation": {...}, "rpe_rotation": {...}, "alignment": {...},
/// "pairs": {...}, "final": {...}} (docs/eval.md).
nlohmann::json toJson(const EvalReport& report);

}  // namespace sim::eval
