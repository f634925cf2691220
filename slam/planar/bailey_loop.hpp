#pragma once
// The simulation of Bailey, Nieto, Guivant, Stevens and Nebot ("Consistency of the EKF-SLAM
// algorithm", IROS 2006) as an Eigen-only generator: a car-like vehicle steered toward the
// waypoints of a closed loop at constant speed, noisy (speed, steer) controls at 40 Hz turned
// into robot-frame increments (bicycle_motion.hpp), and range-bearing observations of the
// landmarks in its frontal half-disc every 0.2 s. The truth is deterministic (it follows the
// commanded controls); each run draws its own noise from (seed, run, stream name).
// docs/planar-slam.md, section 11.

#include <cstdint>
#include <vector>

#include "slam/planar/huang_circle.hpp"
#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/util/rng.hpp"

namespace slam {

struct BaileyLoopConfig {
  double speed = 3.0;                       ///< commanded forward speed [m/s]
  double max_steer = 0.523598775598299;     ///< steer limit [rad] (30 deg)
  double max_steer_rate = 0.349065850398866;  ///< steer rate limit [rad/s] (20 deg/s)
  double wheelbase = 4.0;                   ///< [m]
  double dt = 0.025;                        ///< control interval [s]
  int observe_every = 8;                    ///< control steps per observation (8: every 0.2 s)
  double at_waypoint = 1.0;                 ///< distance at which the next waypoint is taken [m]
  int loops = 1;                            ///< times the waypoint list is driven, >= 1
  double sigma_v = 0.3;                     ///< speed noise standard deviation [m/s]
  double sigma_steer = 0.0523598775598299;  ///< steer noise standard deviation [rad] (3 deg)
  double max_range = 30.0;                  ///< sensor range [m]; field of view: the frontal half-disc
  double sigma_range = 0.1;                 ///< range noise standard deviation [m]
  double sigma_bearing = 0.0174532925199433;  ///< bearing noise standard deviation [rad] (1 deg)
  /// Multiply the measured increment (and its covariance's square root) by exp(sigma_steer^2 / 2),
  /// which makes it an unbiased estimate of the true one: E[cos(g + e)] = cos(g) exp(-s^2 / 2)
  /// for e ~ N(0, s^2), so the raw increment turns and advances too little on average. Off in
  /// Bailey's simulator (and by default); docs/planar-slam.md, section 13.3.
  bool unbiased_increment = false;
  /// Waypoints of the loop [m] (empty: the example map of Bailey's simulator, baileyExampleWaypoints()).
  std::vector<Vec2> waypoints;
  /// Landmarks [m] (empty: the example map's 35, baileyExampleLandmarks()).
  std::vector<Vec2> landmarks;
  /// The true (speed [m/s], steer [rad]) of every control step, given by another driver
  /// (sim's pure pursuit, robot.driver); empty: the steering toward the waypoints below. Each
  /// speed > 0 and steer within max_steer.
  std::vector<Vec2> commands;
};

/// The 17 waypoints and 35 landmarks of example_webmap.mat, the map that ships with Bailey's
/// MATLAB SLAM simulators (a loop of about 635 m; values as transcribed in a public C++ port).
std::vector<Vec2> baileyExampleWaypoints();
std::vector<Vec2> baileyExampleLandmarks();

/// Throws std::invalid_argument naming the first bad field.
void validate(const BaileyLoopConfig& c);

/// One Monte Carlo run. The vehicle starts at the origin heading along +x and steers toward
/// the current waypoint: the steer moves toward wrap(bearing of the waypoint - phi) by at most
/// max_steer_rate dt per step and is clamped to +-max_steer; the next waypoint is taken within
/// at_waypoint of the current one, and the run ends when the last waypoint of the last loop is
/// reached. Noise streams (seed, run, "planar/bailey_controls"), (seed, run, "planar/range_bearing").
class BaileyLoopRun {
 public:
  BaileyLoopRun(const BaileyLoopConfig& config, std::uint64_t seed, std::uint64_t run);

  const std::vector<Vec2>& landmarks() const { return landmarks_; }
  /// Control steps in the run (the same for every run: the truth has no noise).
  int steps() const { return static_cast<int>(commands_.size()); }
  int step() const { return step_; }
  const Vec3& truePose() const { return x_true_; }
  PlanarTruth truth() const { return PlanarTruth{x_true_, &landmarks_}; }
  /// The commanded (speed, steer) of control step k (0-based), the truth's controls.
  const Vec2& command(int k) const { return commands_[static_cast<std::size_t>(k)]; }
  /// Moves the truth one control step; returns the increment of the noisy controls and its
  /// covariance J_d_u diag(sigma_v^2, sigma_steer^2) J_d_u^T. Requires step() < steps().
  PlanarOdometry advance();
  /// The noisy (speed, steer) of the last advance() [m/s, rad] (the controls its increment came from).
  const Vec2& lastControl() const { return last_control_; }
  /// Replace the true pose now (a truth from elsewhere, e.g. a Box2D body that collided): the
  /// next advance() moves on from it and observe() measures from it.
  void setTruePose(const Vec3& x) { x_true_ = x; }
  /// True when the sensor reports at the current step (every observe_every control steps).
  bool observationDue() const { return step_ % config_.observe_every == 0; }
  /// Noisy observations of the landmarks within max_range in front of the vehicle
  /// (positive forward distance), in landmark order.
  std::vector<RangeBearingObservation> observe();

 private:
  BaileyLoopConfig config_;
  std::vector<Vec2> landmarks_;
  std::vector<Vec2> commands_;  // (speed, steer) per control step
  Vec3 x_true_ = Vec3::Zero();
  int step_ = 0;
  Vec2 last_control_ = Vec2::Zero();
  Rng control_rng_;
  Rng measurement_rng_;
};

}  // namespace slam
