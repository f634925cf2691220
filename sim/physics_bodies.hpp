#pragma once
// The Box2D bodies of a scenario's walls, obstacles and moving objects, and the behaviours that
// command the moving ones: one implementation for the camera scenarios' world (sim/world.hpp)
// and for the planar robot's (sim/planar/robot_body.hpp), so that an object given the same
// configuration moves the same way in both. Box2D's types are only declared here; the
// definitions stay in the .cpp files that include <box2d/box2d.h>.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/scenario.hpp"
#include "slam/util/rng.hpp"

class b2World;
class b2Body;

namespace sim {

/// A static Box2D body at (p, yaw) with the footprint's shape: frictionless, density 0.
b2Body* addStaticFootprint(b2World& world, const Eigen::Vector2d& p, double yaw, const Footprint& fp);
/// A wall as a static Box2D box of its length and thickness (centre, heading returned when not null).
b2Body* addStaticWall(b2World& world, const WallConfig& w, Eigen::Vector2d* centre = nullptr, double* yaw = nullptr);

/// The moving objects of a scenario as dynamic Box2D bodies of `world`, one random stream each
/// ((seed, run, "behaviour/<name>")), commanded by their behaviours before every Box2D step:
/// constant_velocity and waypoints set the velocity each step (contacts stop an object but do
/// not turn it), random_walk diffuses the heading, bounce flies free with elastic contacts.
class MovingObjects {
 public:
  /// `category`: the Box2D collision category bits of the objects' fixtures (filtering only).
  MovingObjects(b2World& world, const std::vector<ObjectConfig>& objects, std::uint64_t seed, std::uint64_t run,
                std::uint16_t category = 0x0001);

  /// Set each body's velocity for the Box2D step that starts at time t [s] and lasts dt [s].
  void command(double t, double dt);

  std::size_t size() const { return bodies_.size(); }
  Eigen::Vector2d position(std::size_t i) const;  ///< footprint centre [m]
  double yaw(std::size_t i) const;                 ///< [rad]
  Eigen::Vector2d velocity(std::size_t i) const;  ///< [m/s]
  double yawRate(std::size_t i) const;             ///< [rad/s]

 private:
  std::vector<ObjectConfig> objects_;
  std::vector<b2Body*> bodies_;
  std::vector<double> heading_;         // random_walk: heading [rad]
  std::vector<std::size_t> waypoint_;   // waypoints: index of the current target
  std::vector<slam::Rng> rng_;
};

}  // namespace sim
