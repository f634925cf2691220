#pragma once
// Bearing-only tracker (BOT) of one moving feature: a robocentric EKF whose state is the
// feature's position in inverse scaling in the CURRENT camera frame plus its velocity, also
// in inverse scaling: x = [X' Y' Z' w | u], p_c = [X' Y' Z'] / w, v = u / w the target's world
// velocity written in current-camera coordinates. Scaling the velocity by w too makes the
// whole state homogeneous and the motion model linear in it (the pseudo-linear model of
// slam/observability); with v itself in the state the product w v dt is linearised and the
// filter is inconsistent once both are uncertain (docs/bot.md, "Why u = w v"). The camera's
// ego-motion between frames moves the state (and its uncertainty enters the tracker); the
// measurement is the pixel K proj([X' Y' Z']).
// Derivations: docs/bot.md.

#include <Eigen/Core>
#include <vector>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/se3.hpp"

namespace slam {

using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

/// Index of each part of the tracker state.
struct BotStateIndex {
  static constexpr int X = 0;  ///< X' Y' Z' (3)
  static constexpr int w = 3;  ///< inverse scale (1)
  static constexpr int u = 4;  ///< scaled velocity u = w v (3) [1/s], current-camera coordinates
};

/// Camera motion from frame k to frame k+1 as it acts on coordinates: p_{c,k+1} = R p_{c,k} + T,
/// i.e. R = R_wc(k+1)^T R_wc(k), T = R_wc(k+1)^T (t_wc(k) - t_wc(k+1)). Its uncertainty, when
/// there is one, is a 6x6 covariance of the pose perturbation of docs/geometry.md applied to
/// (R, T): (R Exp(dtheta), T + dT), tau = [dT ; dtheta].
struct EgoMotion {
  Mat3 R = Mat3::Identity();
  Vec3 T = Vec3::Zero();   ///< [m]
  double dt = 0.0;         ///< time from frame k to k+1 [s], > 0
  Mat6 cov = Mat6::Zero(); ///< covariance of [dT ; dtheta]; zero for a known camera
  /// World +z (up) in the coordinates of C_{k+1} (R_wc(k+1)^T e_z), set by egoMotionBetween;
  /// process noise with a vertical part of its own needs it (zero: not known).
  Vec3 up = Vec3::Zero();
};

/// The ego-motion between two camera poses T_wc(k) = a, T_wc(k+1) = b (no uncertainty).
/// J_tau_a, J_tau_b (optional): the ego-motion perturbation tau = [dT ; dtheta] as a function
/// of the pose perturbations of a and of b (posePlus, [dp ; dtheta]) to first order,
///   dT = R_b^T dp_a - R_b^T dp_b + [T]x dtheta_b,   dtheta = dtheta_a - R^T dtheta_b,
/// so that with the joint covariance C of the two poses' errors the ego-motion's covariance
/// is [J_a J_b] C [J_a J_b]^T (docs/bot.md, section 14.1).
EgoMotion egoMotionBetween(const SE3& T_wc_a, const SE3& T_wc_b, double dt, Mat6* J_tau_a = nullptr,
                           Mat6* J_tau_b = nullptr);

/// One motion mode of the tracker: white acceleration, horizontal (per axis, in the world's
/// ground plane) and vertical, each as the sd of the piecewise-constant acceleration of one
/// step (docs/bot.md, section 4), and the mean time the target stays in the mode.
struct BotMotionMode {
  double sigma_acc = 0.1;            ///< horizontal acceleration sd per axis [m/s^2]
  double sigma_acc_vertical = 0.1;   ///< vertical acceleration sd [m/s^2]
  double sojourn = 1.0;              ///< mean time in the mode [s] (> 0); leaving it, each other mode is equally likely
};

struct BotOptions {
  double inverse_depth_mean = 0.25;   ///< prior mean of w at initialisation [1/m]; 1 / typical depth along the optical axis
  double inverse_depth_sigma = 0.125; ///< its sd [1/m]; >= mean / 2 so that w = 0 (infinity) is within 2 sigma
  double sigma_velocity = 1.0;        ///< prior sd of each velocity component [m/s]; covers walking speeds
  double sigma_acc = 0.1;             ///< target acceleration sd per axis [m/s^2] (constant-velocity model)
  double gate_probability = 0.999;    ///< individual-compatibility gate (chi-square, 2 dof)
  /// Vertical acceleration sd [m/s^2] of the single-mode model; < 0: the same as sigma_acc
  /// (isotropic, the first version). A target on the ground plane has none.
  double sigma_acc_vertical = -1.0;
  /// Two or more: an interacting multiple model (IMM) of these constant-velocity modes
  /// replaces the single model (sigma_acc and sigma_acc_vertical are then unused); the
  /// tracker's x and P are the moments of the mixture (docs/bot.md, section 16).
  std::vector<BotMotionMode> modes;
};

/// One step of the model with its Jacobians (all optional):
///   X'+ = R (X' + u dt + w a dt^2 / 2) + w T,   w+ = w,   u+ = R (u + w a dt),
/// a the target's acceleration over the step (process noise, zero mean). J_x (7x7) w.r.t.
/// the state, J_m (7x6) w.r.t. the ego-motion perturbation [dT ; dtheta], J_a (7x3) w.r.t. a.
Vec7 botPredict(const Vec7& x, const EgoMotion& m, const Eigen::Vector3d& a, Mat7* J_x = nullptr,
                Eigen::Matrix<double, 7, 6>* J_m = nullptr, Eigen::Matrix<double, 7, 3>* J_a = nullptr);

/// Pixel of the tracker state: uv = project(cam, X'), J_uv_x (2x7; zero on w and v).
/// Returns false when the point is not in front of the camera: sign(w) Z' <= 0 (sign(0) = +1).
bool botMeasure(const Pinhole& cam, const Vec7& x, Eigen::Vector2d* uv,
                Eigen::Matrix<double, 2, 7>* J_uv_x = nullptr);

/// The tracked point in the world: p_w = t_wc + R_wc X'/w, v_w = R_wc u/w, as y = [p_w ; v_w]
/// with J_y_x (6x7) and J_y_pose (6x6, w.r.t. the camera pose perturbation [dp ; dtheta]).
/// Returns false when |w| <= 1e-10 |X'| (at infinity: no finite point).
bool botToWorld(const Vec7& x, const SE3& T_wc, Vec6* y, Eigen::Matrix<double, 6, 7>* J_y_x = nullptr,
                Mat6* J_y_pose = nullptr);

/// The tracker: state, covariance, initialisation, predict and update.
class BearingOnlyTracker {
 public:
  /// Undelayed initialisation from pixel uv with pixel sd sigma_px: X' = backProject(uv)
  /// (z = 1, so 1/w is the depth along the optical axis), w = options.inverse_depth_mean,
  /// u = w v0; P from the pixel noise, inverse_depth_sigma and sigma_velocity (the exact
  /// covariance of the product u = w v of the two independent priors).
  BearingOnlyTracker(const Pinhole& cam, const BotOptions& options, const Eigen::Vector2d& uv, double sigma_px,
                     const Eigen::Vector3d& v0 = Eigen::Vector3d::Zero());
  /// A tracker from a given state and covariance (tests, other initialisations).
  BearingOnlyTracker(const Pinhole& cam, const BotOptions& options, const Vec7& x, const Mat7& P);

  /// Propagate through the ego-motion m: P <- J_x P J_x^T + sigma_acc^2 E[w^2] G G^T +
  /// J_m m.cov J_m^T, G = J_a / w (the acceleration noise enters scaled by w).
  void predict(const EgoMotion& m);

  struct UpdateResult {
    bool in_front = true;   ///< false: the prediction is behind the camera (nothing applied)
    bool accepted = false;  ///< passed the gate and was fused
    double chi2 = 0.0;      ///< nu^T S^-1 nu of the innovation (2 dof)
    bool ok = true;         ///< false: S not positive definite (nothing applied)
  };
  /// Gate the pixel uv (sd sigma_px) and fuse it; P stays symmetric.
  UpdateResult update(const Eigen::Vector2d& uv, double sigma_px);

  /// The estimate: of the single model, or the moments of the IMM's mixture.
  const Vec7& x() const { return x_; }
  const Mat7& P() const { return P_; }
  /// IMM: the probability of each mode (empty for the single model).
  const std::vector<double>& modeProbabilities() const { return mu_; }
  /// Finite, symmetric within 1e-9 relative, non-negative diagonal (every mode's too).
  bool healthy() const;

 private:
  struct Mode {
    Vec7 x;
    Mat7 P;
  };
  void initModes();
  void combine();
  Pinhole cam_;
  BotOptions options_;
  Vec7 x_;
  Mat7 P_;
  std::vector<Mode> modes_;  // IMM only
  std::vector<double> mu_;   // IMM only
};

/// The prediction of one constant-velocity model (mean and covariance) through m, with
/// horizontal and vertical acceleration sd sigma_h, sigma_v (sigma_v < 0: isotropic sigma_h):
/// P <- J_x P J_x^T + E[w^2] G Q_a G^T + J_m m.cov J_m^T (docs/bot.md, sections 4, 5 and 16).
void botPredictMoments(Vec7* x, Mat7* P, const EgoMotion& m, double sigma_h, double sigma_v);

/// IMM transition probabilities over dt: stay in mode i with exp(-dt / sojourn_i), leave to
/// each other mode with the rest divided equally. Row i: from mode i.
Eigen::MatrixXd botModeTransitions(const std::vector<BotMotionMode>& modes, double dt);

}  // namespace slam
