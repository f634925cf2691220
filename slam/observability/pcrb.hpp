#pragma once
// Posterior Cramér-Rao bound of bearing-only tracking along a known true trajectory
// (Tichavsky, Muravchik, Nehorai 1998, information recursion): the smallest error
// covariance any estimator of the target's relative position and velocity can reach given
// the tracker's prior, the target's acceleration noise and the pixel noise. Computed in the
// Cartesian robocentric state z = [p_c ; v_c] (the bound is invariant under the change of
// parametrization, and the world-frame position and velocity only rotate it for a known
// camera). Derivation: docs/observability.md.

#include <Eigen/Core>

#include "slam/bot/bearing_only_tracker.hpp"

namespace slam {

/// The tracker's initial covariance (BearingOnlyTracker's undelayed prior with pixel sd
/// sigma_px) mapped to z = [p_c ; v_c] at the true point p_c_true (first order, at the truth).
Mat6 botPriorCartesian(const Pinhole& cam, const BotOptions& options, const Eigen::Vector3d& p_c_true,
                       double sigma_px);

/// The information recursion J_{k+1} = (Q_k + F_k J_k^-1 F_k^T)^-1 + H_{k+1}^T R^-1 H_{k+1}
/// with F_k = [[R, R dt], [0, R]], Q_k from the acceleration sd (and the ego-motion's
/// covariance, when it has one), H the projection Jacobian at the true point.
class PosteriorCrb {
 public:
  /// prior_cov: covariance of z at the first frame (botPriorCartesian); the first bearing's
  /// information is added by the first update().
  PosteriorCrb(const Pinhole& cam, const Mat6& prior_cov, double sigma_acc);
  /// Through the ego-motion to the next frame.
  void predict(const EgoMotion& m);
  /// A bearing of the true point p_c_true (current camera frame) with pixel sd sigma_px.
  void update(const Eigen::Vector3d& p_c_true, double sigma_px);
  /// The bound J^-1 on the covariance of z = [p_c ; v_c].
  Mat6 bound() const;
  /// sqrt(trace) of its position and velocity blocks: the smallest achievable RMSE [m], [m/s].
  double positionRmseBound() const;
  double velocityRmseBound() const;

 private:
  Pinhole cam_;
  double sigma_acc_;
  Mat6 J_;  // information matrix
};

}  // namespace slam
