// The planar robot as a Box2D body (sim/planar/robot_body.hpp): with nothing in the way it
// follows the truth of the course generators (Huang's circles, Bailey's loop) to Box2D's single
// precision; a wall across its path stops it.
#include <catch2/catch.hpp>
#include <cmath>

#include "sim/planar/planar_run.hpp"
#include "sim/planar/robot_body.hpp"
#include "sim/scenario_loader.hpp"
#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/huang_circle.hpp"

namespace {

double headingDiff(double a, double b) { return std::abs(slam::wrapAngle(a - b)); }

}  // namespace

TEST_CASE("the Box2D unicycle follows Huang's circles as the generator's truth does", "[planar][unit][box2d]") {
  // 2500 steps of 1 s (ten loops), the commanded v = 0.2 m/s, w = 0.025 rad/s.
  slam::HuangCircleConfig c;
  slam::HuangCircleRun truth(c, 1, 0);
  sim::PlanarRobotBody body(truth.truePose(), {}, {});
  double worst_p = 0.0, worst_phi = 0.0;
  for (int k = 0; k < 2500; ++k) {
    truth.advance();
    body.driveUnicycle(c.v, c.w, c.dt);
    worst_p = std::max(worst_p, (body.pose().head<2>() - truth.truePose().head<2>()).norm());
    worst_phi = std::max(worst_phi, headingDiff(body.pose()(2), truth.truePose()(2)));
  }
  INFO("worst position difference " << worst_p << " m, heading " << worst_phi << " rad");
  // Free motion ends each step at odometryMotion(x, d), the generator's own arithmetic.
  CHECK(worst_p == 0.0);
  CHECK(worst_phi == 0.0);
  CHECK(body.collisionSteps() == 0);
}

TEST_CASE("the Box2D car follows Bailey's loop as the generator's truth does", "[planar][unit][box2d]") {
  // The whole loop (8776 control steps of 0.025 s, about 635 m at 3 m/s) with the commanded
  // speed and steer of the waypoint steering.
  slam::BaileyLoopConfig c;
  slam::BaileyLoopRun truth(c, 1, 0);
  sim::PlanarRobotBody body(truth.truePose(), {}, {});
  double worst_p = 0.0, worst_phi = 0.0;
  for (int k = 0; k < truth.steps(); ++k) {
    const slam::Vec2 u = truth.command(k);
    truth.advance();
    body.driveBicycle(u(0), u(1), c.wheelbase, c.dt);
    worst_p = std::max(worst_p, (body.pose().head<2>() - truth.truePose().head<2>()).norm());
    worst_phi = std::max(worst_phi, headingDiff(body.pose()(2), truth.truePose()(2)));
  }
  INFO("worst position difference " << worst_p << " m, heading " << worst_phi << " rad");
  CHECK(worst_p == 0.0);
  CHECK(worst_phi == 0.0);
  CHECK(body.collisionSteps() == 0);
}

TEST_CASE("a wall across the Box2D robot's path stops it", "[planar][unit][box2d]") {
  // Straight along +x at 1 m/s from the origin, heading 0; a wall (thickness 0.1 m) at x = 5.
  sim::WallConfig wall;
  wall.from = Eigen::Vector2d(5.0, -3.0);
  wall.to = Eigen::Vector2d(5.0, 3.0);
  sim::PlanarRobotBodyOptions o;
  o.radius = 0.5;
  sim::PlanarRobotBody body(slam::Vec3::Zero(), {wall}, {}, o);
  for (int k = 0; k < 40; ++k) body.driveUnicycle(1.0, 0.0, 0.1);  // 4 m: free
  CHECK(body.pose()(0) == Approx(4.0).margin(1e-5));
  CHECK(body.collisionSteps() == 0);
  for (int k = 0; k < 60; ++k) body.driveUnicycle(1.0, 0.0, 0.1);  // 6 m more: blocked at 5 - 0.05 - 0.5
  CHECK(body.pose()(0) < 4.45 + 0.02);
  CHECK(body.pose()(0) > 4.45 - 0.05);
  CHECK(std::abs(body.pose()(1)) < 1e-4);
  CHECK(body.collisionSteps() > 0);
  // Turning in place near heading pi keeps the heading wrapped to (-pi, pi].
  sim::PlanarRobotBody spin(slam::Vec3(0, 0, M_PI - 1e-3), {}, {});
  spin.driveUnicycle(0.0, 0.01, 1.0);
  CHECK(spin.pose()(2) == Approx(-M_PI + 9e-3).margin(1e-5));
  CHECK_THROWS_AS(sim::PlanarRobotBody(slam::Vec3::Zero(), {}, {}, sim::PlanarRobotBodyOptions{0.0}), std::invalid_argument);
}

TEST_CASE("truth: box2d gives huang_circles the same run bit for bit, and a wall in the way changes it",
          "[planar][scenario][box2d]") {
  const std::string file = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/huang_circles.yaml";
  auto load = [&](const std::vector<std::string>& ov) {
    const sim::LoadResult r = sim::loadScenarioFile(file, ov);
    for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
    return *r.scenario;
  };
  const sim::Scenario gen = load({"duration=300"});
  const sim::Scenario box = load({"duration=300", "robot.truth=box2d"});
  // A wall across the circle's right side (x = 7, the circle reaches x = 8 at t = 63 s).
  const sim::Scenario wall =
      load({"duration=300", "robot.truth=box2d", "robot.walls=[{from: [7, 4], to: [7, 12]}]"});
  sim::PlanarRun a(gen, 0), b(box, 0), w(wall, 0);
  double worst = 0.0, worst_wall = 0.0;
  while (!a.done()) {
    a.next(), b.next(), w.next();
    worst = std::max(worst, (a.camera().T_wc.t - b.camera().T_wc.t).norm());
    worst_wall = std::max(worst_wall, (a.camera().T_wc.t - w.camera().T_wc.t).norm());
    const Eigen::Vector3d& p = w.camera().T_wc.t;
    if (p.y() > 4.0 && p.y() < 12.0) CHECK(p.x() < 7.0 - 0.05 - 0.3 + 0.01);  // never into the wall
  }
  CHECK(worst == 0.0);
  CHECK(b.collisionSteps() == 0);
  CHECK(w.collisionSteps() > 0);
  CHECK(worst_wall > 0.5);
  // The keys of the Box2D truth without it are an error naming them.
  const sim::LoadResult bad = sim::loadScenarioFile(file, {"robot.radius=0.5"});
  REQUIRE_FALSE(bad.ok());
  CHECK(sim::formatDiagnostic(bad.errors.front()).find("robot.radius: is used with truth: box2d only") != std::string::npos);
}
