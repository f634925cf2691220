#pragma once
// The simulation of Huang, Mourikis and Roumeliotis (IJRR 2010, section 7.1) as a small,
// Eigen-only generator: a robot driving circles at constant commanded velocities, point
// landmarks scattered about the circle, noisy velocity odometry turned into robot-frame
// increments, and range-bearing observations of the landmarks within range. One Rng per noise
// stream, seeded from (seed, run, stream name), so a run reproduces bit for bit.
// The noise values are documented choices (docs/planar-slam.md, section 4).

#include <cstdint>
#include <vector>

#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/util/rng.hpp"

namespace slam {

struct HuangCircleConfig {
  double v = 0.2;                 ///< commanded forward speed [m/s]
  double w = 0.025;               ///< commanded turn rate [rad/s]; circle radius v / w = 8 m
  double dt = 1.0;                ///< time step [s]
  int steps = 2500;               ///< propagation steps per run (2500 s: about 10 loops)
  int landmarks = 20;             ///< landmarks, spread evenly in angle about the circle
  /// Landmarks lie inside or outside the circle (each side with probability 1/2) at a distance
  /// from it uniform in [landmark_clearance, landmark_spread] [m]: off the path, so the robot
  /// never drives through one (a landmark passed at 0.5 m makes the bearing strongly
  /// nonlinear, and the ideal EKF inconsistent).
  double landmark_clearance = 1.0;
  double landmark_spread = 3.0;
  double min_range = 0.5;         ///< sensor minimum range [m]
  double max_range = 5.0;         ///< sensor maximum range [m] (field of view 360 degrees)
  double sigma_v_fraction = 0.02; ///< forward-speed noise standard deviation as a fraction of v
  double sigma_w = 0.00523598775598299;  ///< turn-rate noise standard deviation [rad/s] (0.3 deg/s)
  double sigma_range = 0.1;       ///< range noise standard deviation [m]
  double sigma_bearing = 0.0872664625997165;  ///< bearing noise standard deviation [rad] (5 deg)
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const HuangCircleConfig& c);

/// Measured odometry of one step: the increment and its covariance.
struct PlanarOdometry {
  Vec3 d = Vec3::Zero();    ///< robot-frame increment from the measured velocities
  Mat3 cov = Mat3::Zero();  ///< J_d_vw diag(sigma_v^2, sigma_w^2) J_d_vw^T (rank 2)
};

/// One Monte Carlo run: the truth (the same circle for every run; landmarks drawn from
/// (seed, 0, "planar/landmarks"), shared by every run) and its noise streams
/// ((seed, run, "planar/odometry"), (seed, run, "planar/range_bearing")).
class HuangCircleRun {
 public:
  HuangCircleRun(const HuangCircleConfig& config, std::uint64_t seed, std::uint64_t run);

  const std::vector<Vec2>& landmarks() const { return landmarks_; }
  /// The true pose at the current step (step 0: the origin, heading 0).
  const Vec3& truePose() const { return x_true_; }
  int step() const { return step_; }
  /// Moves the truth one step along the commanded arc; returns the measured odometry.
  PlanarOdometry advance();
  /// The measured (v, w) of the last advance() [m/s, rad/s] (the controls its increment came from).
  const Vec2& lastControl() const { return last_control_; }
  /// Replace the true pose now (a truth from elsewhere, e.g. a Box2D body that collided): the
  /// next advance() moves on from it and observe() measures from it.
  void setTruePose(const Vec3& x) { x_true_ = x; }
  /// Noisy range-bearing observations of the landmarks within [min_range, max_range] of the
  /// true pose now, in landmark order.
  std::vector<RangeBearingObservation> observe();
  /// The truth now, for an ideal filter or for scoring.
  PlanarTruth truth() const { return PlanarTruth{x_true_, &landmarks_}; }

 private:
  HuangCircleConfig config_;
  std::vector<Vec2> landmarks_;
  Vec3 x_true_ = Vec3::Zero();
  int step_ = 0;
  Vec2 last_control_ = Vec2::Zero();
  Rng odometry_rng_;
  Rng measurement_rng_;
};

}  // namespace slam
