#include "sim/scenario_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/trajectory.hpp"
#include "slam/geometry/pinhole.hpp"

namespace sim::yaml {

namespace {

/// A footprint on the ground plane: an oriented rectangle (half sizes) or a circle.
struct Shape2 {
  bool circle = false;
  Eigen::Vector2d c = Eigen::Vector2d::Zero();  ///< centre [m]
  Eigen::Vector2d u = Eigen::Vector2d::UnitX();  ///< rectangle: unit axis of half size h.x()
  Eigen::Vector2d h = Eigen::Vector2d::Zero();   ///< rectangle half sizes [m]
  double r = 0;                                  ///< circle radius [m]
};

Shape2 shapeOf(const Footprint& f, const Eigen::Vector2d& p, double yaw) {
  Shape2 s;
  s.c = p;
  if (f.shape == Footprint::Shape::Circle) {
    s.circle = true;
    s.r = f.radius;
  } else {
    s.u = {std::cos(yaw), std::sin(yaw)};
    s.h = 0.5 * f.size;
  }
  return s;
}

Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

// Closest point of rectangle `a` to point q.
Eigen::Vector2d closestOnRect(const Shape2& a, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - a.c;
  const double x = std::clamp(d.dot(a.u), -a.h.x(), a.h.x());
  const double y = std::clamp(d.dot(perp(a.u)), -a.h.y(), a.h.y());
  return a.c + x * a.u + y * perp(a.u);
}

// Half extent of rectangle `a` projected on unit axis n.
double extent(const Shape2& a, const Eigen::Vector2d& n) {
  return a.h.x() * std::abs(a.u.dot(n)) + a.h.y() * std::abs(perp(a.u).dot(n));
}

// True when the interiors overlap by more than `tol` [m] (touching is allowed).
bool overlap(const Shape2& a, const Shape2& b, double tol = 1e-6) {
  if (a.circle && b.circle) return (a.c - b.c).norm() < a.r + b.r - tol;
  if (a.circle || b.circle) {
    const Shape2& rect = a.circle ? b : a;
    const Shape2& circ = a.circle ? a : b;
    const Eigen::Vector2d d = circ.c - rect.c;
    if (std::abs(d.dot(rect.u)) <= rect.h.x() && std::abs(d.dot(perp(rect.u))) <= rect.h.y()) return true;
    return (circ.c - closestOnRect(rect, circ.c)).norm() < circ.r - tol;
  }
  // Separating axes of two rectangles: their four edge normals.
  for (const Eigen::Vector2d& n : {a.u, perp(a.u), b.u, perp(b.u)})
    if (std::abs((b.c - a.c).dot(n)) >= extent(a, n) + extent(b, n) - tol) return false;
  return true;
}

std::string label(const std::string& kind, std::size_t i, const std::string& name) {
  return kind + " " + std::to_string(i) + (name.empty() ? "" : " ('" + name + "')");
}

}  // namespace

namespace {

// Each moving object of the list under `key` of `section` clear of the walls, the obstacles,
// the objects before it and the `extra` shapes (each with its description) at t = 0.
void checkObjectsClear(MapReader& section, const std::string& key, const std::vector<WallConfig>& walls,
                       const std::vector<ObstacleConfig>& obstacles, const std::vector<ObjectConfig>& objects,
                       std::vector<std::pair<Shape2, std::string>> fixed) {
  const YAML::Node nodes = section.get(key);
  std::vector<Shape2> moving;
  for (const ObjectConfig& o : objects) moving.push_back(shapeOf(o.footprint, o.position, o.yaw));
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const WallConfig& wall = walls[i];
    const Eigen::Vector2d d = wall.to - wall.from;
    Footprint f;
    f.size = {d.norm(), wall.thickness};
    fixed.emplace_back(shapeOf(f, 0.5 * (wall.from + wall.to), std::atan2(d.y(), d.x())),
                       label("wall", i, wall.name));
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    fixed.emplace_back(shapeOf(obstacles[i].footprint, obstacles[i].position, obstacles[i].yaw),
                       label("obstacle", i, obstacles[i].name));
  if (!nodes.IsSequence()) return;
  for (std::size_t i = 0; i < moving.size() && i < nodes.size(); ++i) {
    const std::string path = indexPath(section.at(key), i);
    for (const auto& [shape, what] : fixed)
      if (overlap(moving[i], shape))
        section.diag().error(nodes[i].Mark(), path,
                             "starts inside " + what + " (their footprints overlap at t = 0); move it clear");
    for (std::size_t k = 0; k < i; ++k)
      if (overlap(moving[i], moving[k]))
        section.diag().error(nodes[i].Mark(), path,
                             "overlaps " + label("object", k, objects[k].name) +
                                 " at t = 0 (their footprints intersect); move them apart");
  }
}

}  // namespace

void checkRobotGeometry(MapReader& robot, const PlanarConfig& p, const Eigen::Vector2d& start) {
  if (!p.box2d || p.objects.empty()) return;
  Shape2 disc;
  disc.circle = true;
  disc.c = start;
  disc.r = p.radius;
  checkObjectsClear(robot, "objects", p.walls, p.obstacles, p.objects, {{disc, "the robot (robot.radius at its start)"}});
}

void checkWorldGeometry(MapReader& world, const Scenario& s) {
  const WorldConfig& w = s.world;
  checkObjectsClear(world, "objects", w.walls, w.obstacles, w.objects, {});

  // The known target must be in view at the first frame: each point's depth along the optical
  // axis in the sensor's [min_depth, max_depth] and its noise-free pixel inside the image,
  // from the base trajectory's pose at t = 0. Jitter (a per-run draw), occlusion, dropout,
  // noise and the sensor's margin_px are left out (a point in the margin band is in the image;
  // docs/scenario-format.md says why). A camera on a body depends on the world's first step:
  // not checked.
  if (w.target.points.empty() || s.camera.trajectory.type == TrajectoryConfig::Type::Body) return;
  const slam::SE3 T_wc = makeBaseTrajectory(s.camera.trajectory)->at(0.0).T_wc;
  const slam::Pinhole& cam = s.camera.intrinsics;
  const SensorConfig& sensor = s.sensor;
  const YAML::Node target = world.get("target");
  const YAML::Node points = target.IsMap() ? target["points"] : YAML::Node();
  for (std::size_t i = 0; i < w.target.points.size(); ++i) {
    const Eigen::Vector3d p_c = T_wc.R.transpose() * (w.target.points[i] - T_wc.t);
    std::string why;
    if (p_c.z() <= 0) {
      why = "is behind the camera at t = 0 (depth " + fmt(p_c.z()) + " m along the optical axis)";
    } else if (p_c.z() < sensor.min_depth || p_c.z() > sensor.max_depth) {
      why = "is at depth " + fmt(p_c.z()) + " m along the optical axis at t = 0, outside the sensor's depth range [" +
            fmt(sensor.min_depth) + ", " + fmt(sensor.max_depth) + "] m (sensor.min_depth, sensor.max_depth)";
    } else {
      const Eigen::Vector2d uv = slam::project(cam, p_c);
      if (!slam::inImage(cam, uv))
        why = "projects to pixel (" + fmt(uv.x()) + ", " + fmt(uv.y()) + ") at t = 0, outside the " +
              std::to_string(cam.width) + " x " + std::to_string(cam.height) + " image: u must be in [-0.5, " +
              fmt(cam.width - 0.5) + "), v in [-0.5, " + fmt(cam.height - 0.5) + ")";
    }
    if (why.empty()) continue;
    const YAML::Mark mark = points.IsSequence() && i < points.size() ? points[i].Mark() : world.mark();
    world.diag().error(mark, indexPath(world.at("target.points"), i),
                       why + "; a known target must be in view of the camera at the start");
  }
}

}  // namespace sim::yaml
