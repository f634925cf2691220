// Absolute and relative pose error (translation part and rotation angle) and their summary
// statistics, with the definitions of evo (evo/core/metrics.py, evo/core/filters.py); see
// docs/eval.md.
#pragma once

#include <Eigen/Dense>
#include <utility>
#include <vector>

#include "sim/eval/trajectory.hpp"

namespace sim::eval {

/// Summary of a list of errors, as evo's PE.get_all_statistics (numpy semantics).
struct ErrorStatistics {
  double rmse = 0.0;    ///< sqrt(mean(e^2))
  double mean = 0.0;
  double median = 0.0;  ///< mean of the two middle values for an even count (numpy.median)
  double std = 0.0;     ///< population standard deviation (numpy.std, ddof = 0)
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;     ///< sum(e^2)
  std::size_t n = 0;    ///< number of errors; all fields are 0 when n = 0
};

ErrorStatistics computeStatistics(const std::vector<double>& errors);

/// APE, translation part: e_i = |p_ref_i - p_est_i| for registered columns (asserted equal
/// counts). Align the estimate first if wanted (alignment.hpp).
std::vector<double> apeTranslation(const Eigen::Matrix3Xd& p_ref, const Eigen::Matrix3Xd& p_est);
/// The same on two associated trajectories (same length, asserted).
std::vector<double> apeTranslation(const Trajectory& ref, const Trajectory& est);

/// Rotation angle of R in [0, 180] degrees, as atan2(|vee(R - R^T)| / 2, (tr R - 1) / 2):
/// accurate near 0 and near 180 degrees, where acos of the trace alone loses half the digits.
/// R need not be exactly orthonormal (KITTI rows as written).
double rotationAngleDeg(const slam::Mat3& R);

/// APE, rotation part (evo's --pose_relation angle_deg): e_i = angle(R_ref_i^T R_est_i) in
/// degrees, on two associated trajectories (same length, asserted), after any alignment.
std::vector<double> apeRotationDeg(const Trajectory& ref, const Trajectory& est);

enum class DeltaUnit {
  kFrames,  ///< delta counts poses
  kMeters,  ///< delta is a travelled path length [m]
};

using IndexPairs = std::vector<std::pair<std::size_t, std::size_t>>;

/// evo's filter_pairs_by_index with all_pairs = false: ids 0, d, 2d, ... and their
/// consecutive pairs. delta >= 1.
IndexPairs pairsByFrames(std::size_t n_poses, std::size_t delta);

/// evo's filter_pairs_by_path with all_pairs = false: walk the poses accumulating the path
/// length |t_k - t_(k-1)|; each time it reaches delta, index k is kept and the sum restarts
/// at 0. Pairs are consecutive kept indices. The first kept index is where the path from pose
/// 0 first reaches delta (not 0). evo's tolerance (rel_delta_tol, 10%) is used only in
/// all-pairs mode, so it plays no part here. delta > 0.
IndexPairs pairsByPath(const std::vector<slam::SE3>& poses, double delta);

struct RpeOptions {
  double delta = 1.0;                   ///< pair spacing in `unit`; evo's default 1 frame
  DeltaUnit unit = DeltaUnit::kFrames;
  bool pairs_from_reference = false;    ///< pick pairs on the reference (evo's
                                        ///< --pairs_from_reference); default: on the estimate
};

struct RpeResult {
  IndexPairs pairs;            ///< (i, j) index pairs into the associated trajectories
  std::vector<double> errors;  ///< |trans(E_ij)| per pair [m]
  std::vector<double> rotation_errors_deg;  ///< angle(rot(E_ij)) per pair [deg], parallel to errors
};

/// E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j), Q the reference, P the estimate (already aligned or
/// scaled as wanted), errors |trans(E_ij)| and the angle of rot(E_ij) = (R_Qi^T R_Qj)^T
/// (R_Pi^T R_Pj) in degrees (the same pairs). Both trajectories associated (same length).
RpeResult rpeTranslation(const Trajectory& ref, const Trajectory& est, const RpeOptions& opt = {});

}  // namespace sim::eval
