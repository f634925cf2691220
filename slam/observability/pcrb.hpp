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

/// One step of the target in z = [p_c ; v_c] (the Cartesian form of the tracker's model):
///   p+ = R (p + v dt + a dt^2 / 2) + T,   v+ = R (v + a dt),
/// with J_next_z (6x6), J_next_m (6x6, w.r.t. the ego-motion perturbation tau = [dT ; dtheta]
/// applied as (R Exp(dtheta), T + dT)) and J_next_a (6x3, w.r.t. a). All optional.
Vec6 cartesianTargetPredict(const Vec6& z, const EgoMotion& m, const Eigen::Vector3d& a, Mat6* J_next_z = nullptr,
                            Mat6* J_next_m = nullptr, Eigen::Matrix<double, 6, 3>* J_next_a = nullptr);

/// The information recursion J_{k+1} = (Q_k + F_k J_k^-1 F_k^T)^-1 + H_{k+1}^T R^-1 H_{k+1}
/// with F_k = [[R, R dt], [0, R]], Q_k from the acceleration sd (and the ego-motion's
/// covariance, when it has one), H the projection Jacobian at the true point.
class PosteriorCrb {
 public:
  /// prior_cov: covariance of z at the first frame (botPriorCartesian); the first bearing's
  /// information is added by the first update(). botPriorCartesian already holds the pixel
  /// the tracker initialised from, so a bound that mirrors a tracker which does not fuse that
  /// pixel again starts with predict(), not with update().
  PosteriorCrb(const Pinhole& cam, const Mat6& prior_cov, double sigma_acc);
  /// Through the ego-motion to the next frame, the camera known: m.cov must be zero
  /// (asserted), because its contribution depends on the true state; use the overload below.
  void predict(const EgoMotion& m);
  /// Through the ego-motion to the next frame; z_true = [p_c ; v_c], the true target at the
  /// frame the motion starts from, is where the Jacobian of m.cov's contribution is taken
  /// (Q_k += J_next_m m.cov J_next_m^T). Equals predict(m) when m.cov is zero.
  void predict(const EgoMotion& m, const Vec6& z_true);
  /// A bearing of the true point p_c_true (current camera frame) with pixel sd sigma_px.
  void update(const Eigen::Vector3d& p_c_true, double sigma_px);
  /// The bound J^-1 on the covariance of z = [p_c ; v_c].
  Mat6 bound() const;
  /// sqrt(trace) of its position and velocity blocks: the smallest achievable RMSE [m], [m/s].
  double positionRmseBound() const;
  double velocityRmseBound() const;
  /// The information matrix J itself (the inverse of bound()).
  const Mat6& information() const { return J_; }

 private:
  Pinhole cam_;
  double sigma_acc_;
  Mat6 J_;  // information matrix
};

}  // namespace slam
