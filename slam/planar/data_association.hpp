#pragma once
// Data association of range-bearing returns without ids to the landmarks of a planar EKF-SLAM
// map (docs/planar-slam.md, section 16): individual compatibility (a chi-square gate on each
// return-landmark innovation), nearest neighbour on it, and Neira and Tardos' joint
// compatibility branch and bound (JCBB; "Data association in stochastic mapping using the
// joint compatibility test", IEEE T-RA 17(6), 2001): the largest set of pairings whose stacked
// innovation is jointly compatible, ties broken by the smaller joint Mahalanobis distance.
//
// The inputs are what the filter predicts: z_hat_i for each landmark i and the joint
// covariance C = H P H^T of all predicted measurements (2L x 2L, H the stacked measurement
// Jacobians); the returns' noise R is added on the paired blocks' diagonal. Bearings are
// compared wrapped (rangeBearingInnovation).

#include <Eigen/Core>
#include <vector>

#include "slam/planar/planar_motion.hpp"

namespace slam {

enum class AssociationMethod {
  Known,             ///< the returns' own ids (a return without one is not used)
  NearestNeighbour,  ///< each landmark to its nearest individually compatible return, greedily by distance
  Jcbb,              ///< joint compatibility branch and bound
};

/// "known", "nn", "jcbb".
const char* associationMethodName(AssociationMethod m);

struct AssociationOptions {
  AssociationMethod method = AssociationMethod::Known;
  /// Individual compatibility: d^2 = nu^T (C_ii + R)^-1 nu below the chi-square (2 dof)
  /// quantile of this probability. In (0, 1).
  double gate_probability = 0.99;
  /// JCBB: the stacked innovation of p pairings below the chi-square (2p dof) quantile of this
  /// probability. In (0, 1).
  double joint_probability = 0.99;
  /// JCBB: search nodes per scan before the best hypothesis so far is taken (node_limit set). >= 1.
  long max_nodes = 200000;
  /// Tentative landmarks (the estimator's, slam/planar/planar_estimator.hpp): a landmark a
  /// return starts must be paired again, `confirm_hits` returns in all counting the first,
  /// within its first `confirm_scans` scans, or it is removed from the state (clutter rarely
  /// is). confirm_hits 1: every landmark is kept. >= 1 each.
  int confirm_hits = 2;
  int confirm_scans = 5;
};

/// The outcome for each return.
struct AssociationResult {
  static constexpr int kNew = -1;      ///< compatible with no landmark: a new landmark
  static constexpr int kDropped = -2;  ///< compatible with some landmark but left unpaired: not used
  std::vector<int> landmark;           ///< per return: the landmark's index in z_hat, kNew or kDropped
  int pairs = 0;                       ///< returns paired with a landmark
  double joint_d2 = 0.0;               ///< joint Mahalanobis distance of the pairing (0 without pairs)
  long nodes = 0;                      ///< JCBB search nodes visited (0 for nearest neighbour)
  bool node_limit = false;             ///< JCBB stopped at max_nodes with the best hypothesis so far
};

/// Pair the returns z (sd R) with the predicted landmarks z_hat (joint covariance C, 2L x 2L)
/// by options.method (NearestNeighbour or Jcbb; Known is the caller's and throws
/// std::invalid_argument, as do inconsistent sizes or bad options). Deterministic: ties are
/// broken by return index, then landmark index.
AssociationResult associate(const std::vector<Vec2>& z, const Mat2& R, const std::vector<Vec2>& z_hat,
                            const Eigen::MatrixXd& C, const AssociationOptions& options);

/// Joint Mahalanobis distance of a pairing (pairing[k]: landmark index of return k, or < 0 for
/// none): nu^T S^-1 nu over the paired returns, S = their blocks of C plus R on the diagonal.
/// Infinity when S is not positive definite; 0 without pairs.
double jointMahalanobis(const std::vector<Vec2>& z, const Mat2& R, const std::vector<Vec2>& z_hat,
                        const Eigen::MatrixXd& C, const std::vector<int>& pairing);

}  // namespace slam
