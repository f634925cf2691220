#pragma once
// sim::PlanarRun: a planar robot scenario (`robot:`) as a run source. One frame per
// range-bearing scan; the odometry samples since the previous scan (a unicycle's BodyVelocity,
// a car's SpeedSteer, each held until the next) come before the scan. The truth, the odometry
// and the returns come from the course generator of slam/planar (Huang's circles, Bailey's
// loop) with its own random streams (with `truth: box2d` the truth is a Box2D body driven by
// the commanded controls, sim/planar/robot_body.hpp), so that a run's events are those the planar Monte Carlo
// harness (slam/planar/planar_monte_carlo.hpp) feeds its filters. docs/planar-slam.md, section 15.

#include <vector>

#include "sim/run_source.hpp"
#include "sim/scenario.hpp"
#include "sim/world.hpp"
#include "slam/planar/planar_motion.hpp"

namespace sim {

class PlanarRun : public RunSource {
 public:
  /// Precondition: scenario.planar is set.
  PlanarRun(const Scenario& scenario, std::uint64_t run);

  int frameCount() const override { return static_cast<int>(frames_.size()); }
  bool done() const override { return next_ >= frameCount(); }
  const std::vector<slam::SensorEvent>& next() override;
  int frameIndex() const override { return next_ - 1; }
  double frameTime() const override { return frames_[static_cast<std::size_t>(next_ - 1)].t; }
  const slam::Frame& measurements() const override { return no_frame_; }

  const FeatureIdLayout& ids() const override { return ids_; }
  /// The robot's body frame (x forward, y left, z up) at z = 0 as the "camera" of the truth.
  const CameraState& camera() const override { return camera_; }
  /// Landmark i (id i) at [x, y, 0], static.
  bool feature(int id, Eigen::Matrix<double, 6, 1>* y, int* object) const override;
  Eigen::Vector3d staticPoint(int i) const override;

  /// The true pose [x, y, phi] at time t of a control step (nearest step); false outside the run.
  bool truePoseAt(double t, slam::Vec3* pose) const;
  const std::vector<slam::Vec2>& landmarks() const { return landmarks_; }
  /// truth: box2d: the control steps in which the robot touched something (a wall, an
  /// obstacle, a pole or a moving object), and those in which it touched a moving object.
  int collisionSteps() const { return collision_steps_; }
  int objectCollisionSteps() const { return object_collision_steps_; }
  /// robot.objects: their planar states at every frame (scan), frame by frame (a_w and yaw_acc
  /// zero); empty without objects.
  const std::vector<std::vector<ObjectState>>& objectStates() const { return object_states_; }

 private:
  struct FrameData {
    double t = 0.0;
    int step = 0;  // control step of the scan
    std::vector<slam::SensorEvent> events;
  };
  double control_dt_ = 1.0;
  std::vector<slam::Vec3> poses_;  // per control step 0 .. S
  std::vector<slam::Vec2> landmarks_;
  std::vector<FrameData> frames_;
  FeatureIdLayout ids_;
  CameraState camera_;
  slam::Frame no_frame_;
  int next_ = 0;
  int collision_steps_ = 0;
  int object_collision_steps_ = 0;
  std::vector<std::vector<ObjectState>> object_states_;
};

}  // namespace sim
