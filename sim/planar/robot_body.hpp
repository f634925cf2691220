#pragma once
// sim::PlanarRobotBody: the planar robot as a Box2D body (a disc) among static walls and
// obstacles, driven by control inputs: a unicycle's (speed, turn rate) or a car's (speed,
// steer) over a control step. The step's robot-frame increment (unicycleIncrement's exact arc,
// bicycleIncrement's Euler step: the generators' models) sets the chord the body runs along
// over its Box2D substeps; free motion is integrated in double precision beside Box2D, so that
// with nothing in the way each step ends at the motion model's pose (to rounding), and from a
// substep where it touches a wall or an obstacle on its position is Box2D's (it stops, or slides).
// The disc has a fixed rotation: frictionless contacts give it no torque, and the heading is
// the integral of the controls. The scenario's moving objects (robot.objects) share the robot's
// Box2D world, commanded by the same behaviours as the camera scenarios' (sim/physics_bodies.hpp):
// they collide with the robot and occlude its returns. docs/planar-slam.md, section 15.5.

#include <memory>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/world.hpp"
#include "slam/planar/planar_motion.hpp"

namespace sim {

struct PlanarRobotBodyOptions {
  double radius = 0.3;   ///< footprint radius [m]; typical 0.2-1
  int substeps = 8;      ///< Box2D steps per control step, >= 1
  double density = 50.0; ///< [kg/m^2]
  /// false: the moving objects pass through the robot (they still block its rays and meet
  /// walls, obstacles, poles and each other); an experiment's control, not a physical case.
  bool objects_collide = true;
};

class PlanarRobotBody {
 public:
  /// start: the initial pose [x, y, heading] [m, m, rad]; `objects` move by their behaviours from
  /// t = 0, their random streams those of (seed, run). Throws std::invalid_argument on bad options.
  PlanarRobotBody(const slam::Vec3& start, const std::vector<WallConfig>& walls,
                  const std::vector<ObstacleConfig>& obstacles, const PlanarRobotBodyOptions& options = {},
                  const std::vector<ObjectConfig>& objects = {}, std::uint64_t seed = 1, std::uint64_t run = 0);
  ~PlanarRobotBody();
  PlanarRobotBody(const PlanarRobotBody&) = delete;
  PlanarRobotBody& operator=(const PlanarRobotBody&) = delete;

  /// One control step of dt [s] with forward speed v [m/s] and turn rate w [rad/s].
  void driveUnicycle(double v, double w, double dt);
  /// One control step of dt with speed v [m/s], steer gamma [rad] and wheelbase L [m]
  /// (the rear axle's centre is the body's origin).
  void driveBicycle(double v, double gamma, double wheelbase, double dt);

  /// The pose now [x, y, heading in (-pi, pi]].
  slam::Vec3 pose() const;
  /// Landmarks as poles: static Box2D discs of `radius` at `centres` (pole i is landmark i); the
  /// robot collides with them too.
  void addPoles(const std::vector<slam::Vec2>& centres, double radius);
  /// True when the segment from `from` to pole `pole`'s centre meets a wall, an obstacle or
  /// another pole before it reaches that pole (Box2D ray cast); the robot's own disc is ignored.
  bool occluded(const slam::Vec2& from, int pole) const;
  /// Control steps in which the body touched a wall, an obstacle, a pole or a moving object.
  int collisionSteps() const { return collision_steps_; }
  /// Of those, the steps in which it touched a moving object.
  int objectCollisionSteps() const { return object_collision_steps_; }
  /// Time of the body's world [s]: control steps driven x their dt (a constant dt assumed).
  double time() const { return time_; }
  /// The moving objects' planar states now (a_w and yaw_acc are left zero).
  std::vector<ObjectState> objectStates() const;

 private:
  struct Physics;
  void drive(const slam::Vec3& d, double dt);
  std::unique_ptr<Physics> physics_;
  PlanarRobotBodyOptions options_;
  int collision_steps_ = 0;
  int object_collision_steps_ = 0;
  double time_ = 0.0;
  long steps_ = 0;
};

}  // namespace sim
