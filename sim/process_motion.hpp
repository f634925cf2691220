#pragma once
// A camera perturbation whose truth is a sample of MonoSLAM's own process model
// (slam/monoslam/constant_velocity.hpp): each frame interval adds a white velocity and
// angular-velocity impulse, and the pose moves at constant velocity over the interval.
// Composed on the camera side of the base pose like the hand-shake. docs/consistency.md sec. 6.

#include <Eigen/Core>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/trajectory.hpp"
#include "slam/util/rng.hpp"

namespace sim {

/// The perturbation at one instant: T_wc = T_wc_base * (E, d_c).
struct ProcessMotionSample {
  Eigen::Vector3d d_c = Eigen::Vector3d::Zero();      ///< translation in the base camera frame [m]
  Eigen::Vector3d u_c = Eigen::Vector3d::Zero();      ///< d(d_c)/dt, base camera frame [m/s]
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity();    ///< rotation, R_wc = R_wc_base E
  Eigen::Vector3d w = Eigen::Vector3d::Zero();        ///< body rate of E: dE/dt = E hat(w) [rad/s]
};

/// Frames t_k = k / frame_rate, k = 0..frames-1. The state (d, E, u, w) starts at the identity
/// with zero velocity; for k >= 1, with dt = 1 / frame_rate and V_k, W_k ~ N(0, I3):
///   u_k = u_{k-1} + linear_acc dt V_k,   w_k = w_{k-1} + angular_acc dt W_k,
///   d_k = d_{k-1} + u_k dt,              E_k = E_{k-1} Exp(w_k dt)
/// (the filter's r' = r + (v + V) dt, q' = q (x) q((omega + Omega) dt), v' = v + V,
/// omega' = omega + Omega). Between frames the motion is that of the interval: for t in
/// (t_{k-1}, t_k], d = d_{k-1} + u_k (t - t_{k-1}), E = E_{k-1} Exp(w_k (t - t_{k-1})), with
/// velocity u_k and rate w_k (the velocity at a frame is that of the interval that ends there,
/// as in the filter's predicted state). Before t = 0 the identity; after the last frame the
/// last interval's velocity continues. Velocity is piecewise constant: the acceleration is a
/// train of impulses, which no IMU can sample (the scenario loader refuses that pair).
class ProcessModelMotion {
 public:
  /// Keeps the state and impulses of every frame (19 doubles, 152 B a frame).
  /// Draws every impulse now, in this order: for k = 1..frames-1, three normal() for V_k
  /// (x, y, z) then three for W_k (6 (frames - 1) draws, also when a sigma is 0).
  /// Preconditions: linear_acc, angular_acc >= 0; frame_rate > 0; frames >= 1.
  ProcessModelMotion(const JitterConfig& cfg, double frame_rate, int frames, slam::Rng& rng);

  /// The perturbation at time t [s].
  ProcessMotionSample at(double t) const;

  /// The drawn velocity impulses u_k - u_{k-1} [m/s] and w_k - w_{k-1} [rad/s], k = 1..frames-1
  /// (element k - 1), as integrated (for tests of the statistics).
  const std::vector<Eigen::Vector3d>& linearImpulses() const { return dv_; }
  const std::vector<Eigen::Vector3d>& angularImpulses() const { return dw_; }

  double frameInterval() const { return dt_; }

 private:
  double rate_, dt_;
  std::vector<Eigen::Vector3d> d_, u_, w_;  ///< per frame k
  std::vector<Eigen::Vector4d> q_;          ///< E_k as a Hamilton quaternion (w, x, y, z)
  std::vector<Eigen::Vector3d> dv_, dw_;
};

/// The base state with the perturbation composed on the camera side: p = p_b + R_b d,
/// R = R_b E, v = v_b + R_b (w_b x d + u), omega_c = E^T omega_b + w, and the accelerations
/// of the composition without the impulses (which have no finite value):
/// a = a_b + R_b (w_b x (w_b x d) + alpha_b x d + 2 w_b x u), alpha_c = E^T alpha_b + (E^T w_b) x w.
CameraState applyProcessMotion(const CameraState& base, const ProcessMotionSample& s);

}  // namespace sim
