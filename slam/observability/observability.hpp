#pragma once
// Observability of bearing-only tracking through the tracker's pseudo-linear ("shadow")
// model. With u = w v the robocentric state s = [X' Y' Z' w u] moves LINEARLY,
//   s_{k+1} = F_k s_k,  F_k = [[R, T, R dt], [0, 1, 0], [0, 0, R]]   (7 x 7),
// R, T the camera motion from frame k to k+1 (p_{k+1} = R p_k + T), and each bearing
// (x_k, y_k) in normalized image coordinates gives two homogeneous rows with H_k s_k = 0,
//   H_k = [[1, 0, -x_k, 0, 0, 0, 0], [0, 1, -y_k, 0, 0, 0, 0]].
// The stacked O_k = [H_0; H_1 F_0; H_2 F_1 F_0; ...] has the true s_0 in its null space (the
// homogeneous scale); the target is observable exactly when that null space is
// one-dimensional, rank 6 of 7. Derivation and the numerical rules: docs/observability.md.

#include <Eigen/Core>

#include "slam/bot/bearing_only_tracker.hpp"

namespace slam {

/// F_k of the pseudo-linear model for the ego-motion m (m.R, m.T, m.dt; m.cov is ignored).
Mat7 pseudoLinearTransition(const EgoMotion& m);

/// The two homogeneous rows of a bearing xy = (X/Z, Y/Z) in normalized image coordinates.
Eigen::Matrix<double, 2, 7> pseudoLinearRows(const Eigen::Vector2d& xy);

/// The pseudo-linear state of a point p_c (Z != 0) moving with velocity v_c, both in the
/// camera frame: s = [p_c / Z ; 1 / Z ; v_c / Z] (the tracker's X' with Z' = 1, w = 1/Z, u = w v).
Vec7 pseudoLinearState(const Eigen::Vector3d& p_c, const Eigen::Vector3d& v_c);

struct ObservabilityOptions {
  /// Numerical rank: singular values (of the column-equilibrated O_k) above
  /// rank_tolerance times the largest count. The rounding floor of noise-free O_k is about
  /// 1e-15 relative; see docs/observability.md for how the default was chosen (measured:
  /// floor <= 1.0e-15 over 1000 frames, weakest observable test case 1.2e-5). In (0, 1).
  double rank_tolerance = 1e-10;
};

struct ObservabilityReport {
  int bearings = 0;                       ///< bearings stacked (rows = 2 x bearings)
  Vec7 singular_values = Vec7::Zero();    ///< of O_k D, decreasing; D = diag(1 / column norms of O_k)
  Vec7 column_norms = Vec7::Zero();       ///< of O_k (the inverse of the scaling D)
  int rank = 0;                           ///< numerical rank by ObservabilityOptions::rank_tolerance
  double index = 0.0;                     ///< observability index: singular_values(5) / singular_values(0) (the 6th over the largest)
  Vec7 null_vector = Vec7::Zero();        ///< right singular vector of the smallest singular value, in s coordinates, unit norm
  double null_angle = 0.0;                ///< angle [rad] between null_vector and the reference state (NaN without one), in [0, pi/2]
};

/// Accumulates O_k along a track without storing it: a 7x7 triangular factor R_k with
/// O_k^T O_k = R_k^T R_k, updated by Householder QR as rows arrive (O(1) per bearing, no
/// squaring of the condition number), and the product Phi = F_{k-1} ... F_0.
/// Feed it the TRUE (noise-free) bearings and ego-motions: the rank is a property of the
/// geometry; noisy bearings fill the null space and give rank 7.
class ObservabilityAccumulator {
 public:
  explicit ObservabilityAccumulator(const ObservabilityOptions& options = {});
  /// The ego-motion from the frame of the last bearing (or of the start) to the next one.
  void addMotion(const EgoMotion& m);
  /// A bearing at the current frame: appends H_k Phi.
  void addBearing(const Eigen::Vector2d& xy);
  /// Singular values, rank, index and null vector of the current O_k. `reference`, if given,
  /// is compared with the null vector (e.g. the true s_0 at the first bearing's frame);
  /// the angle is taken in the equilibrated coordinates, between D^-1 s and the scaled
  /// null vector.
  ObservabilityReport report(const Vec7* reference = nullptr) const;
  int bearings() const { return bearings_; }

 private:
  ObservabilityOptions options_;
  Mat7 R_ = Mat7::Zero();
  Mat7 Phi_ = Mat7::Identity();
  int bearings_ = 0;
};

}  // namespace slam
