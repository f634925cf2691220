#pragma once
// Checks of a scenario's geometry at t = 0 that the keys' own ranges cannot see: a moving
// object starting inside a wall, an obstacle or another object (Box2D pushes them apart on
// the first step, a jump no trajectory file shows), and a known-target point out of the
// camera's view at t = 0 (behind it, outside the sensor's depth range or outside the image:
// the estimator is given a target it cannot see). Internal to the scenario schema.

#include <yaml-cpp/yaml.h>

#include "sim/scenario.hpp"
#include "sim/yaml_reader.hpp"

namespace sim::yaml {

/// Reports each such mistake at the object's or the target point's node, with its key path.
/// `world` is the reader of the world section (for the marks of its lists); run it only on
/// a scenario without other errors (the trajectory must be buildable).
void checkWorldGeometry(MapReader& world, const Scenario& s);

/// The same check of a planar robot's moving objects (robot.objects, truth: box2d) against its
/// walls, obstacles, each other and the robot's disc at `start` [m].
void checkRobotGeometry(MapReader& robot, const PlanarConfig& p, const Eigen::Vector2d& start);

}  // namespace sim::yaml
