// Bailey's configuration (slam/planar/bicycle_motion, bailey_loop): the bicycle increment's
// Jacobians against central differences at hard points, the waypoint-steering truth and its
// sensor, and the EKFs' consistency on the loop (fixed seeds; docs/planar-slam.md, section 11).
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/bicycle_motion.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "slam/planar/range_bearing.hpp"
#include "tests/slam/matrix_match.hpp"

using slam::Mat3;
using slam::Mat32;
using slam::Vec2;
using slam::Vec3;

namespace {

struct WrapMinus {
  int angle_index;
  template <class Y>
  Eigen::VectorXd operator()(const Y& a, const Y& b) const {
    Eigen::VectorXd d = a - b;
    d(angle_index) = slam::wrapAngle(d(angle_index));
    return d;
  }
};

const double kDeg = M_PI / 180.0;

}  // namespace

TEST_CASE("bicycleIncrement Jacobian matches central differences and moves along the steered direction",
          "[planar][jacobian]") {
  const double dt = 0.025, B = 4.0;
  // Steer 0, tiny, at the limits, beyond them (the model itself has none), near +-90 deg.
  for (double g : {0.0, 1e-9, 30.0 * kDeg, -30.0 * kDeg, 1.2, -M_PI / 2 + 1e-6, 3.0})
    for (double v : {3.0, 0.0, -1.5}) {
      INFO("v " << v << " gamma " << g);
      Mat32 J;
      const Vec3 d = slam::bicycleIncrement(v, g, dt, B, &J);
      const auto f = [&](const Eigen::Vector2d& u) { return slam::bicycleIncrement(u(0), u(1), dt, B); };
      CHECK_MATRIX_NEAR(J, slam::numericJacobian(f, Eigen::Vector2d(v, g)), 1e-9);
      // Through the odometry model: p' = p + v dt [cos(phi + g), sin(phi + g)], phi' = phi + v dt sin(g) / B.
      for (double phi : {0.0, M_PI, -M_PI, M_PI - 1e-9, -2.0}) {
        const Vec3 x(5.0, -3.0, phi);
        const Vec3 out = slam::odometryMotion(x, d);
        CHECK(out(0) == Approx(5.0 + v * dt * std::cos(phi + g)).margin(1e-14));
        CHECK(out(1) == Approx(-3.0 + v * dt * std::sin(phi + g)).margin(1e-14));
        CHECK(std::abs(slam::wrapAngle(out(2) - phi - v * dt * std::sin(g) / B)) < 1e-14);
      }
    }
}

TEST_CASE("the bicycle step's Jacobians w.r.t. pose and controls match central differences", "[planar][jacobian]") {
  // The filter's propagation x' = odometryMotion(x, bicycleIncrement(u)): Phi = J_out_x and
  // G_u = J_out_d J_d_u, differentiated at once, with headings at 0 and across +-pi.
  const double dt = 0.025, B = 4.0;
  for (double phi : {0.0, 1e-7, M_PI, -M_PI, M_PI - 1e-9, 1.0})
    for (double g : {0.0, 0.4, -30.0 * kDeg}) {
      const Vec3 x(-2.0, 7.0, phi);
      const Eigen::Vector2d u(3.0, g);
      Mat32 J_d_u;
      Mat3 J_out_x, J_out_d;
      const Vec3 d = slam::bicycleIncrement(u(0), u(1), dt, B, &J_d_u);
      slam::odometryMotion(x, d, &J_out_x, &J_out_d);
      const auto f_x = [&](const Vec3& xx) { return slam::odometryMotion(xx, d); };
      const auto f_u = [&](const Eigen::Vector2d& uu) {
        return slam::odometryMotion(x, slam::bicycleIncrement(uu(0), uu(1), dt, B));
      };
      INFO("phi " << phi << " gamma " << g);
      CHECK_MATRIX_NEAR(J_out_x, slam::numericJacobian(f_x, x, 3, slam::EuclideanPlus{}, WrapMinus{2}), 1e-8);
      const Eigen::MatrixXd G = J_out_d * J_d_u;
      CHECK_MATRIX_NEAR(G, slam::numericJacobian(f_u, u, 2, slam::EuclideanPlus{}, WrapMinus{2}), 1e-8);
    }
}

TEST_CASE("Bailey's loop: the truth steers through every waypoint within the steer and rate limits",
          "[planar][unit]") {
  slam::BaileyLoopConfig c;
  slam::BaileyLoopRun a(c, 1, 0), b(c, 1, 7);
  REQUIRE(a.steps() == b.steps());
  const std::vector<Vec2> wp = slam::baileyExampleWaypoints();
  REQUIRE(wp.size() == 17);
  REQUIRE(a.landmarks().size() == 35);
  // About one loop of 635 m at 3 m/s (plus the 43 m to the first waypoint): 200-260 s.
  CHECK(a.steps() * c.dt > 200.0);
  CHECK(a.steps() * c.dt < 260.0);
  std::size_t next = 0;
  double prev_steer = 0.0;
  int observations = 0;
  while (a.step() < a.steps()) {
    const Vec2 u = a.command(a.step());
    CHECK(u(0) == c.speed);
    CHECK(std::abs(u(1)) <= c.max_steer + 1e-15);
    CHECK(std::abs(u(1) - prev_steer) <= c.max_steer_rate * c.dt + 1e-15);
    prev_steer = u(1);
    a.advance();
    b.advance();
    REQUIRE(a.truePose() == b.truePose());  // the truth has no noise
    if (next < wp.size() && (a.truePose().head<2>() - wp[next]).norm() < c.at_waypoint) ++next;
    if (a.observationDue()) {
      ++observations;
      for (const auto& o : a.observe()) {
        const Vec2 z = slam::rangeBearing(a.truePose(), a.landmarks()[static_cast<std::size_t>(o.landmark)]);
        CHECK(z(0) < c.max_range);
        CHECK(std::abs(z(1)) < M_PI / 2);  // the frontal half-disc
        CHECK(std::abs(o.z(0) - z(0)) < 6.0 * c.sigma_range);
      }
    }
  }
  CHECK(next == wp.size());
  CHECK(observations == a.steps() / c.observe_every);
  CHECK_THROWS_AS(a.advance(), std::logic_error);
}

TEST_CASE("Bailey's loop refuses bad configurations, naming the field", "[planar][unit]") {
  const auto fails = [](auto edit, const char* field) {
    slam::BaileyLoopConfig c;
    edit(c);
    try {
      slam::BaileyLoopRun run(c, 1, 0);
      FAIL("no exception for " << field);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains(field));
    }
  };
  fails([](slam::BaileyLoopConfig& c) { c.wheelbase = 0.0; }, "wheelbase");
  fails([](slam::BaileyLoopConfig& c) { c.max_steer = 2.0; }, "max_steer");
  fails([](slam::BaileyLoopConfig& c) { c.observe_every = 0; }, "observe_every");
  fails([](slam::BaileyLoopConfig& c) { c.sigma_bearing = -1.0; }, "sigma_bearing");
  fails([](slam::BaileyLoopConfig& c) { c.loops = 0; }, "loops");
  fails([](slam::BaileyLoopConfig& c) { c.waypoints = {Vec2(1.0, 0.0)}; }, "waypoints");
  // A waypoint inside the turning circle beside the start cannot be reached within 1 m.
  fails([](slam::BaileyLoopConfig& c) { c.waypoints = {Vec2(0.0, 7.0), Vec2(0.1, 7.0)}; c.at_waypoint = 0.01; },
        "waypoints");
}
