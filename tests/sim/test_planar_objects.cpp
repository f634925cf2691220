// Moving objects in the planar robot's Box2D world (robot.objects, sim/planar/robot_body.hpp):
// they move by the camera world's behaviours (sim/physics_bodies.hpp), push the robot when they
// meet it, and block the range-bearing sensor's rays. docs/planar-slam.md, section 15.5.
#include <catch2/catch.hpp>
#include <cmath>

#include "sim/planar/planar_run.hpp"
#include "sim/planar/robot_body.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/world.hpp"

namespace {

sim::ObjectConfig walker(const std::string& name, const Eigen::Vector2d& p) {
  sim::ObjectConfig o;
  o.name = name;
  o.footprint.shape = sim::Footprint::Shape::Box;
  o.footprint.size = Eigen::Vector2d(0.5, 0.3);
  o.footprint.height = 1.7;
  o.position = p;
  o.feature_count = 0;
  return o;
}

sim::Scenario load(const std::string& file, const std::vector<std::string>& overrides) {
  const sim::LoadResult r = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  return *r.scenario;
}

std::string firstError(const std::string& file, const std::vector<std::string>& overrides) {
  const sim::LoadResult r = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  return r.ok() ? std::string() : sim::formatDiagnostic(r.errors.front());
}

}  // namespace

TEST_CASE("an object moves the same in the camera world and in the planar robot's", "[planar][unit][box2d]") {
  // A random walker and a waypoint walker, no walls: the camera world at 10 frames/s with 4
  // Box2D substeps and the robot's world at control steps of 0.1 s with 4 substeps both step
  // Box2D by 0.025 s and draw the random walk from the same stream, so the paths agree to the
  // last bit while the (still) robot stays clear of them.
  sim::ObjectConfig a = walker("random", Eigen::Vector2d(5.0, 0.0));
  a.behaviour.type = sim::BehaviourConfig::Type::RandomWalk;
  a.behaviour.speed = 0.8;
  a.behaviour.heading_noise = 0.7;
  sim::ObjectConfig b = walker("waypoints", Eigen::Vector2d(-4.0, 2.0));
  b.behaviour.type = sim::BehaviourConfig::Type::Waypoints;
  b.behaviour.waypoints = {Eigen::Vector2d(-4.0, 6.0), Eigen::Vector2d(-8.0, 6.0)};
  b.behaviour.speed = 0.6;
  b.behaviour.start_after = 1.0;

  sim::Scenario s;
  s.seed = 5;
  s.camera.frame_rate = 10.0;
  s.world.physics.substeps = 4;
  s.world.objects = {a, b};
  sim::World world(s, 3);
  sim::PlanarRobotBodyOptions o;
  o.substeps = 4;
  sim::PlanarRobotBody robot(slam::Vec3::Zero(), {}, {}, o, {a, b}, 5, 3);
  double worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    world.advanceFrame();
    robot.driveUnicycle(0.0, 0.0, 0.1);
    const std::vector<sim::ObjectState> r = robot.objectStates();
    REQUIRE(r.size() == 2);
    for (std::size_t i = 0; i < 2; ++i) {
      worst = std::max(worst, (r[i].p_w - world.objects()[i].p_w).norm());
      CHECK(r[i].v_w == world.objects()[i].v_w);
    }
  }
  INFO("worst position difference " << worst << " m");
  CHECK(worst == 0.0);
  CHECK(robot.collisionSteps() == 0);
  // The waypoint walker waited 1 s and then walked toward its first point.
  CHECK(world.objects()[1].p_w.y() > 2.0 + 0.5);
}

TEST_CASE("a moving object pushes the still robot and blocks its view of a pole", "[planar][unit][box2d]") {
  // A walker at 1 m/s along -x from x = 3 meets the still robot (radius 0.3 m) at the origin.
  sim::ObjectConfig w = walker("walker", Eigen::Vector2d(3.0, 0.0));
  w.behaviour.type = sim::BehaviourConfig::Type::ConstantVelocity;
  w.behaviour.velocity = Eigen::Vector2d(-1.0, 0.0);
  sim::PlanarRobotBody robot(slam::Vec3::Zero(), {}, {}, {}, {w}, 1, 0);
  robot.addPoles({slam::Vec2(-6.0, 0.0), slam::Vec2(0.0, 6.0)}, 0.1);
  // Before contact the walker moves freely and the robot does not.
  for (int k = 0; k < 10; ++k) robot.driveUnicycle(0.0, 0.0, 0.1);  // 1 s
  CHECK(robot.objectStates()[0].p_w.x() == Approx(2.0).margin(1e-4));
  CHECK(robot.pose().head<2>().norm() == 0.0);
  CHECK(robot.objectCollisionSteps() == 0);
  // Contact at about t = 3 - 0.25 - 0.3 = 2.45 s; by t = 5 s the robot has been pushed along -x.
  for (int k = 0; k < 40; ++k) robot.driveUnicycle(0.0, 0.0, 0.1);
  CHECK(robot.objectCollisionSteps() > 0);
  CHECK(robot.collisionSteps() >= robot.objectCollisionSteps());
  CHECK(robot.pose()(0) < -0.5);
  CHECK(std::abs(robot.pose()(1)) < 0.05);
  // With objects_collide false the walker passes through the robot, which stays put.
  sim::PlanarRobotBodyOptions ghost;
  ghost.objects_collide = false;
  sim::PlanarRobotBody through(slam::Vec3::Zero(), {}, {}, ghost, {w}, 1, 0);
  for (int k = 0; k < 50; ++k) through.driveUnicycle(0.0, 0.0, 0.1);
  CHECK(through.pose().head<2>().norm() == 0.0);
  CHECK(through.collisionSteps() == 0);
  CHECK(through.objectStates()[0].p_w.x() == Approx(-2.0).margin(1e-3));
  // The walker stands between the robot and the pole on -x, not between it and the one on +y.
  const slam::Vec2 from = robot.pose().head<2>();
  CHECK(robot.objectStates()[0].p_w.x() < from.x() + 0.6);
  CHECK_FALSE(robot.occluded(from, 1));
  sim::PlanarRobotBody clear(slam::Vec3::Zero(), {}, {}, {}, {}, 1, 0);
  clear.addPoles({slam::Vec2(-6.0, 0.0)}, 0.1);
  CHECK_FALSE(clear.occluded(slam::Vec2(5.0, 0.0), 0));
  // A walker placed on the ray from (5, 0) to the pole at (-6, 0) hides it.
  sim::ObjectConfig still = walker("still", Eigen::Vector2d(0.0, 0.0));
  still.behaviour.type = sim::BehaviourConfig::Type::ConstantVelocity;
  still.behaviour.velocity = Eigen::Vector2d(0.0, 0.0);
  sim::PlanarRobotBody blocked(slam::Vec3(5.0, 0.0, 0.0), {}, {}, {}, {still}, 1, 0);
  blocked.addPoles({slam::Vec2(-6.0, 0.0)}, 0.1);
  CHECK(blocked.occluded(slam::Vec2(5.0, 0.0), 0));
}

TEST_CASE("a walker of bounded acceleration brakes for the robot instead of pushing it", "[planar][unit][box2d]") {
  // The walker of the push test with behaviour.max_accel = 2 m/s^2 (docs/bot.md 17.6): it
  // brakes for the still robot, a body it can collide with, and stops short of it; with
  // objects_collide false the robot is not in its way and it walks through.
  sim::ObjectConfig w = walker("walker", Eigen::Vector2d(3.0, 0.0));
  w.behaviour.type = sim::BehaviourConfig::Type::ConstantVelocity;
  w.behaviour.velocity = Eigen::Vector2d(-1.0, 0.0);
  w.behaviour.max_accel = 2.0;
  sim::PlanarRobotBody robot(slam::Vec3::Zero(), {}, {}, {}, {w}, 1, 0);
  double fastest = 0.0;
  for (int k = 0; k < 60; ++k) {
    robot.driveUnicycle(0.0, 0.0, 0.1);
    fastest = std::max(fastest, -robot.objectStates()[0].v_w.x());
  }
  CHECK(robot.objectCollisionSteps() == 0);
  CHECK(robot.pose().head<2>().norm() == 0.0);
  CHECK(fastest == Approx(1.0).margin(1e-3));  // it reached its walking speed first
  const double front = robot.objectStates()[0].p_w.x() - 0.25;  // the walker's face towards the robot
  CHECK(front > 0.3);
  CHECK(front < 0.3 + 0.2);
  CHECK(std::abs(robot.objectStates()[0].v_w.x()) < 0.05);
  sim::PlanarRobotBodyOptions ghost;
  ghost.objects_collide = false;
  sim::PlanarRobotBody through(slam::Vec3::Zero(), {}, {}, ghost, {w}, 1, 0);
  for (int k = 0; k < 60; ++k) through.driveUnicycle(0.0, 0.0, 0.1);
  CHECK(through.objectStates()[0].p_w.x() < -2.0);
}

TEST_CASE("robot.objects in huang_circles: truth per scan, collisions counted, occluded returns, the schema's refusals",
          "[planar][scenario][box2d]") {
  // A walker going back and forth across the circle (centre (0, 8), radius 8 m) along y = 8,
  // through the robot's path at x = -8 and x = 8, with the range-bearing model's occlusion.
  const std::vector<std::string> base = {
      "duration=600", "robot.truth=box2d", "robot.sensor={occlusion: true}",
      "robot.objects=[{name: crosser, shape: box, size: [0.6, 0.6], height: 1.7, position: [-10, 8], "
      "behaviour: {type: waypoints, points: [[10, 8], [-10, 8]], speed: 0.35, loop: true}}]"};
  const sim::Scenario s = load("huang_circles.yaml", base);
  REQUIRE(s.planar->objects.size() == 1);
  sim::PlanarRun run(s, 0);
  REQUIRE(run.objectStates().size() == static_cast<std::size_t>(run.frameCount()));
  // At 0.35 m/s the walker covers 20 m in 57 s: it stays on y = 8, between x = -10 and 10.
  for (const auto& frame : run.objectStates()) {
    CHECK(std::abs(frame[0].p_w.y() - 8.0) < 0.5);
    CHECK(std::abs(frame[0].p_w.x()) <= 10.0 + 1e-3);
  }
  // The same run without the walker: the walker hides poles (fewer returns) in some scans.
  std::vector<std::string> none = base;
  none.pop_back();
  const sim::Scenario s0 = load("huang_circles.yaml", none);
  sim::PlanarRun run0(s0, 0);
  CHECK(run0.objectStates().empty());
  long returns = 0, returns0 = 0;
  int fewer = 0, more = 0;
  while (!run.done()) {
    const auto& e = run.next();
    const auto& e0 = run0.next();
    const auto& scan = std::get<slam::RangeBearingScan>(e.back().data);
    const auto& scan0 = std::get<slam::RangeBearingScan>(e0.back().data);
    returns += static_cast<long>(scan.returns.size());
    returns0 += static_cast<long>(scan0.returns.size());
    if (scan.returns.size() < scan0.returns.size()) ++fewer;
    if (scan.returns.size() > scan0.returns.size()) ++more;
  }
  INFO("returns " << returns << " with the walker, " << returns0 << " without; scans with fewer " << fewer);
  CHECK(returns < returns0);
  CHECK(fewer > 0);
  // Once the robot has been pushed off its path a scan can see more; before, never.
  if (run.objectCollisionSteps() == 0) CHECK(more == 0);
  CHECK(run.collisionSteps() >= run.objectCollisionSteps());

  // Refusals: objects without the Box2D truth, feature points on a robot object, a walker
  // starting on the robot.
  CHECK(firstError("huang_circles.yaml", {"robot.objects=[{name: a, shape: circle, radius: 0.3, position: [3, 0], "
                                          "behaviour: {type: constant_velocity, velocity: [0, 1]}}]"})
            .find("robot.objects: is used with truth: box2d only") != std::string::npos);
  CHECK(firstError("huang_circles.yaml",
                   {"robot.truth=box2d", "robot.objects=[{name: a, shape: circle, radius: 0.3, position: [3, 0], "
                                         "features: 10, behaviour: {type: constant_velocity, velocity: [0, 1]}}]"})
            .find("robot.objects[0].features: robot objects carry no feature points") != std::string::npos);
  CHECK(firstError("huang_circles.yaml",
                   {"robot.truth=box2d", "robot.objects=[{name: a, shape: circle, radius: 0.3, position: [0.4, 0], "
                                         "behaviour: {type: constant_velocity, velocity: [0, 1]}}]"})
            .find("robot.objects[0]: starts inside the robot") != std::string::npos);
}
