#pragma once
// sim::World: the ground-plane physics (Box2D) of walls, obstacles and moving objects, and
// the feature points of the scenario. It advances one camera frame at a time with a fixed
// number of Box2D steps and produces render::Scene snapshots. Box2D stays behind this header.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "render/scene.hpp"
#include "sim/scenario.hpp"
#include "slam/util/rng.hpp"

namespace sim {

/// A static feature point of the world.
struct StaticPoint {
  int id = -1;
  Eigen::Vector3d p_w{0, 0, 0};  ///< [m]
};

/// A feature point fixed to a moving object, in the object frame O (origin at the centre of
/// the footprint on the ground, x along the object's yaw, z up).
struct ObjectFeature {
  int id = -1;
  int object = -1;                ///< index into Scenario::world.objects
  Eigen::Vector3d p_o{0, 0, 0};   ///< [m]
};

/// Planar state of a moving object at the current frame.
struct ObjectState {
  Eigen::Vector2d p_w{0, 0};  ///< position of the footprint centre [m]
  double yaw = 0.0;           ///< heading [rad]
  Eigen::Vector2d v_w{0, 0};  ///< velocity [m/s]
  double yaw_rate = 0.0;      ///< [rad/s]
  /// Backward difference of the velocity over the last frame [m/s^2] (Box2D velocities are
  /// piecewise constant between steps, so this is the frame-averaged acceleration).
  Eigen::Vector2d a_w{0, 0};
  double yaw_acc = 0.0;       ///< backward difference of yaw_rate [rad/s^2]

  /// Object-to-world pose (z = 0, rotation about z).
  slam::SE3 pose() const;
};

class World {
 public:
  /// Build the Box2D world and generate the points; `run` selects the random streams.
  World(const Scenario& scenario, std::uint64_t run);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Advance to the next camera frame: `substeps` Box2D steps of 1 / (frame_rate * substeps).
  void advanceFrame();

  int frame() const { return frame_; }
  double time() const;

  /// Static points; the known target's come first (targetCount() of them).
  const std::vector<StaticPoint>& staticPoints() const { return static_points_; }
  int targetCount() const { return static_cast<int>(scenario_.world.target.points.size()); }
  const std::vector<ObjectFeature>& objectFeatures() const { return object_features_; }
  const std::vector<ObjectState>& objects() const { return objects_; }
  /// Walls and obstacles as solids (static, never change).
  const std::vector<render::Solid>& staticSolids() const { return static_solids_; }

  /// World position of an object feature at the current frame.
  Eigen::Vector3d featurePosition(const ObjectFeature& f) const;

  /// Snapshot for a sensor: every point (static, then moving at its current position) and
  /// every solid (static, then the moving objects).
  render::Scene scene(const slam::Pinhole& camera, const slam::SE3& T_wc) const;

 private:
  struct Physics;
  void readStates(bool first);

  const Scenario& scenario_;
  std::unique_ptr<Physics> physics_;
  int frame_ = 0;
  std::vector<StaticPoint> static_points_;
  std::vector<ObjectFeature> object_features_;
  std::vector<ObjectState> objects_;
  std::vector<render::Solid> static_solids_;
};

/// A point drawn uniformly on the lateral surface of a footprint extruded to its height,
/// in the footprint's frame (centre on the ground, z up).
Eigen::Vector3d sampleLateralSurface(const Footprint& fp, slam::Rng& rng);

}  // namespace sim
