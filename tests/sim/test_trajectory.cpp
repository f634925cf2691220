// Tests of sim/trajectory: the analytic derivatives of every base trajectory and of
// cameraOnBody against central differences, and the geometric promises of each type.

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "sim/trajectory.hpp"
#include "tests/sim/camera_state_checks.hpp"
#include "tests/slam/matrix_match.hpp"
#include "slam/geometry/so3.hpp"

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;

using slambot_test::checkDerivatives;
using slambot_test::StateFn;

sim::PoseKey key(double t, const Vector3d& p, double yaw, double pitch, double roll) {
  sim::PoseKey k;
  k.t = t;
  k.position = p;
  k.yaw = yaw;
  k.pitch = pitch;
  k.roll = roll;
  return k;
}

/// A waypoint path with a yaw wrap (3.0 -> -3.0 rad), a pitch close to +pi/2 and rolls.
sim::TrajectoryConfig waypointConfig() {
  sim::TrajectoryConfig cfg;
  cfg.type = sim::TrajectoryConfig::Type::Waypoints;
  cfg.waypoints = {key(0.5, {0, 0, 1.5}, 0.2, 0.0, 0.0), key(2.0, {1.0, 0.5, 1.6}, 3.0, 0.3, -0.2),
                   key(3.0, {2.0, 0.2, 1.4}, -3.0, 1.5, 0.4), key(5.5, {1.5, -1.0, 1.2}, -2.0, -0.4, 0.1),
                   key(6.0, {1.2, -1.2, 1.3}, -1.5, 0.0, 0.0)};
  return cfg;
}

sim::TrajectoryConfig orbitConfig() {
  sim::TrajectoryConfig cfg;
  cfg.type = sim::TrajectoryConfig::Type::Orbit;
  cfg.center = Vector3d(1.0, -0.5, 0.8);
  cfg.radius = 3.0;
  cfg.height = 1.9;
  cfg.angular_rate = 0.4;
  cfg.start_angle = 0.3;
  return cfg;
}

}  // namespace

TEST_CASE("camera rotation follows the PoseKey convention", "[trajectory][unit]") {
  // Zero angles: camera z = world x (forward), camera x = -world y, camera y = -world z.
  const Matrix3d R0 = sim::cameraRotationFromAngles(0, 0, 0);
  CHECK_CLOSE(R0.col(0), Vector3d(0, -1, 0), 1e-15);
  CHECK_CLOSE(R0.col(1), Vector3d(0, 0, -1), 1e-15);
  CHECK_CLOSE(R0.col(2), Vector3d(1, 0, 0), 1e-15);
  // Yaw pi/2 looks along +y; pitch > 0 looks up; roll turns the image about the optical axis.
  CHECK_CLOSE(sim::cameraRotationFromAngles(kPi / 2, 0, 0).col(2), Vector3d(0, 1, 0), 1e-15);
  CHECK(sim::cameraRotationFromAngles(0, 0.3, 0).col(2).z() == Approx(std::sin(0.3)).margin(1e-15));
  const Matrix3d Rr = sim::cameraRotationFromAngles(0, 0, 0.4);
  CHECK_CLOSE(Rr.col(2), Vector3d(1, 0, 0), 1e-15);
  CHECK(Rr.col(0).z() == Approx(-std::sin(0.4)).margin(1e-15));  // x_c = -y_b, y_b tilts up
  const Matrix3d R = sim::cameraRotationFromAngles(1.1, -0.7, 0.25);
  CHECK((R.transpose() * R - Matrix3d::Identity()).norm() < 1e-14);
  CHECK(R.determinant() == Approx(1.0).margin(1e-14));
}

TEST_CASE("anglesLookingAt points the optical axis at the target", "[trajectory][unit]") {
  const Vector3d from(1.0, 2.0, 1.5);
  for (const Vector3d& target : {Vector3d(4, -1, 0.2), Vector3d(-3, 2.5, 3.0), Vector3d(1, 2, 0.0)}) {
    double yaw = 0, pitch = 0;
    sim::anglesLookingAt(from, target, &yaw, &pitch);
    const Matrix3d R = sim::cameraRotationFromAngles(yaw, pitch, 0.0);
    CHECK_CLOSE(R.col(2), (target - from).normalized().eval(), 1e-14);
  }
}

TEST_CASE("static trajectory holds its pose with zero rates", "[trajectory][unit]") {
  sim::TrajectoryConfig cfg;
  cfg.type = sim::TrajectoryConfig::Type::Static;
  cfg.start = key(0, {0.5, -1.0, 1.4}, 0.7, -0.2, 0.1);
  cfg.velocity = Vector3d(1, 2, 3);  // ignored by a static trajectory
  const auto traj = sim::makeBaseTrajectory(cfg);
  for (double t : {0.0, 1.0, 17.5}) {
    const sim::CameraState s = traj->at(t);
    CHECK(s.t == t);
    CHECK(s.T_wc.t == cfg.start.position);
    CHECK(s.T_wc.R == sim::cameraRotationFromAngles(0.7, -0.2, 0.1));
    CHECK(s.v_w.isZero(0.0));
    CHECK(s.a_w.isZero(0.0));
    CHECK(s.omega_c.isZero(0.0));
    CHECK(s.alpha_c.isZero(0.0));
  }
  SECTION("look_at") {
    cfg.look_at = Vector3d(3.0, 2.0, 0.5);
    const sim::CameraState s = sim::makeBaseTrajectory(cfg)->at(2.0);
    CHECK_CLOSE(s.T_wc.R.col(2), (*cfg.look_at - cfg.start.position).normalized().eval(), 1e-14);
    CHECK(std::abs(s.T_wc.R.col(0).z()) < 1e-15);  // roll 0: the image x axis is horizontal
  }
}

TEST_CASE("linear trajectory: constant velocity, fixed orientation", "[trajectory][unit]") {
  sim::TrajectoryConfig cfg;
  cfg.type = sim::TrajectoryConfig::Type::Linear;
  cfg.start = key(0, {0.0, 0.0, 1.5}, 0.3, 0.1, 0.0);
  cfg.velocity = Vector3d(0.5, -0.2, 0.05);
  cfg.look_at = Vector3d(5.0, 1.0, 1.0);
  const auto traj = sim::makeBaseTrajectory(cfg);
  const sim::CameraState s0 = traj->at(0.0), s = traj->at(4.0);
  // look_at fixes the orientation at the start position; it does not track the target.
  CHECK_CLOSE(s0.T_wc.R.col(2), (*cfg.look_at - cfg.start.position).normalized().eval(), 1e-14);
  CHECK(s.T_wc.R == s0.T_wc.R);
  CHECK_CLOSE(s.T_wc.t, (cfg.start.position + 4.0 * cfg.velocity).eval(), 1e-14);
  CHECK(s.v_w == cfg.velocity);
  CHECK(s.a_w.isZero(0.0));
  CHECK(s.omega_c.isZero(0.0));
  // Positions up to ~3 m and h = 1e-4: rounding ~1e-11, truncation 0 (linear).
  const StateFn f = [&](double t) { return traj->at(t); };
  for (double t : {0.0, 1.3, 7.0}) checkDerivatives(f, t, 1e-4, 1e-9, 1e-9);
}

TEST_CASE("orbit keeps its radius and height and looks at the centre", "[trajectory][unit]") {
  const sim::TrajectoryConfig cfg = orbitConfig();
  const auto traj = sim::makeBaseTrajectory(cfg);
  for (double t : {0.0, 1.0, 4.7, 12.3, 40.0}) {
    const sim::CameraState s = traj->at(t);
    const Vector3d& p = s.T_wc.t;
    CHECK((p.head<2>() - cfg.center.head<2>()).norm() == Approx(cfg.radius).epsilon(1e-14));
    CHECK(p.z() == Approx(cfg.height).epsilon(1e-14));
    // The centre, seen from the camera, lies on the optical axis: it projects to the
    // principal point (x/z = y/z = 0) of any pinhole, in front of the camera.
    const Vector3d c_c = s.T_wc.R.transpose() * (cfg.center - p);
    CHECK(c_c.z() > 0.0);
    CHECK(std::abs(c_c.x() / c_c.z()) < 1e-14);
    CHECK(std::abs(c_c.y() / c_c.z()) < 1e-14);
    CHECK(s.v_w.norm() == Approx(cfg.radius * cfg.angular_rate).epsilon(1e-14));
    // The image is not rolled: the camera x axis stays horizontal.
    CHECK(std::abs(s.T_wc.R.col(0).z()) < 1e-14);
  }
}

TEST_CASE("orbit derivatives match central differences", "[trajectory][jacobian]") {
  const auto traj = sim::makeBaseTrajectory(orbitConfig());
  const StateFn f = [&](double t) { return traj->at(t); };
  // |p'''| = r w^3 ~ 0.2, so with h = 1e-4 the truncation is ~3e-10; rounding ~5e-11.
  for (double t : {0.0, 0.9, 3.3, 25.0}) checkDerivatives(f, t, 1e-4, 1e-8, 1e-8);
}

TEST_CASE("waypoint spline passes through the keys, C2 at the knots", "[trajectory][unit]") {
  const sim::TrajectoryConfig cfg = waypointConfig();
  const auto traj = sim::makeBaseTrajectory(cfg);
  for (const sim::PoseKey& k : cfg.waypoints) {
    INFO("key at t = " << k.t);
    const sim::CameraState s = traj->at(k.t);
    CHECK_CLOSE(s.T_wc.t, k.position, 1e-13);
    CHECK_CLOSE(s.T_wc.R, sim::cameraRotationFromAngles(k.yaw, k.pitch, k.roll), 1e-13);
  }
  // C1 and C2: the states just before and just after each interior knot agree. Over
  // 2 delta = 2e-9 s a rate changes by ~2e-9 times the next derivative (<= ~100 here).
  const double delta = 1e-9;
  for (std::size_t i = 1; i + 1 < cfg.waypoints.size(); ++i) {
    const double tk = cfg.waypoints[i].t;
    INFO("knot at t = " << tk);
    const sim::CameraState a = traj->at(tk - delta), b = traj->at(tk + delta);
    CHECK_CLOSE(a.v_w, b.v_w, 1e-6);
    CHECK_CLOSE(a.a_w, b.a_w, 1e-6);
    CHECK_CLOSE(a.omega_c, b.omega_c, 1e-6);
    CHECK_CLOSE(a.alpha_c, b.alpha_c, 1e-6);
  }
  // Natural spline: every channel has a zero second derivative at both ends; for the
  // position channels that is a_w = 0.
  CHECK(traj->at(cfg.waypoints.front().t).a_w.norm() < 1e-12);
  CHECK(traj->at(cfg.waypoints.back().t).a_w.norm() < 1e-12);
}

TEST_CASE("waypoint yaw takes the short way round", "[trajectory][unit]") {
  const sim::TrajectoryConfig cfg = waypointConfig();
  const auto traj = sim::makeBaseTrajectory(cfg);
  // Between yaw 3.0 (t = 2) and yaw -3.0 (t = 3) the heading passes through pi (looking
  // along -x), not through 0. With the unwrapped keys the spline yaw stays within
  // [3.0, 3.29] between these keys and the optical axis x component is near -cos(pitch).
  for (double t : {2.25, 2.5, 2.75}) {
    const Matrix3d R = traj->at(t).T_wc.R;
    const Vector3d fwd = R.col(2);
    INFO("t = " << t << ", forward = " << fwd.transpose());
    CHECK(fwd.x() < 0.0);
    CHECK(std::abs(fwd.y()) < 0.2 * fwd.head<2>().norm());
  }
}

TEST_CASE("waypoint trajectory holds the end poses outside its time range", "[trajectory][unit]") {
  const sim::TrajectoryConfig cfg = waypointConfig();
  const auto traj = sim::makeBaseTrajectory(cfg);
  const sim::PoseKey& first = cfg.waypoints.front();
  const sim::PoseKey& last = cfg.waypoints.back();
  for (double t : {-3.0, 0.0, 0.4999}) {
    const sim::CameraState s = traj->at(t);
    CHECK(s.t == t);
    CHECK_CLOSE(s.T_wc.t, first.position, 1e-15);
    CHECK_CLOSE(s.T_wc.R, sim::cameraRotationFromAngles(first.yaw, first.pitch, first.roll), 1e-15);
    CHECK(s.v_w.isZero(0.0));
    CHECK(s.a_w.isZero(0.0));
    CHECK(s.omega_c.isZero(0.0));
    CHECK(s.alpha_c.isZero(0.0));
  }
  for (double t : {6.0001, 100.0}) {
    const sim::CameraState s = traj->at(t);
    CHECK_CLOSE(s.T_wc.t, last.position, 1e-13);
    CHECK(s.v_w.isZero(0.0));
    CHECK(s.omega_c.isZero(0.0));
  }
  SECTION("a single key is a static pose") {
    sim::TrajectoryConfig one;
    one.type = sim::TrajectoryConfig::Type::Waypoints;
    one.waypoints = {key(1.0, {1, 2, 3}, 0.5, 0.1, 0.0)};
    const auto s = sim::makeBaseTrajectory(one)->at(1.0);
    CHECK(s.T_wc.t == Vector3d(1, 2, 3));
    CHECK(s.v_w.isZero(0.0));
    CHECK(s.omega_c.isZero(0.0));
  }
  SECTION("two keys are a straight segment") {
    sim::TrajectoryConfig two;
    two.type = sim::TrajectoryConfig::Type::Waypoints;
    two.waypoints = {key(0.0, {0, 0, 1}, 0, 0, 0), key(2.0, {2, 4, 1}, 0, 0, 0)};
    const auto s = sim::makeBaseTrajectory(two)->at(0.5);
    CHECK_CLOSE(s.T_wc.t, Vector3d(0.5, 1.0, 1.0), 1e-15);
    CHECK_CLOSE(s.v_w, Vector3d(1, 2, 0), 1e-15);
    CHECK(s.a_w.norm() < 1e-15);
  }
}

TEST_CASE("waypoint derivatives match central differences", "[trajectory][jacobian]") {
  const sim::TrajectoryConfig cfg = waypointConfig();
  const auto traj = sim::makeBaseTrajectory(cfg);
  const StateFn f = [&](double t) { return traj->at(t); };
  // Inside a segment: channels are cubics with |third derivative| <= ~100 here, so with
  // h = 1e-4 the truncation is <= 1e-8 * 100 / 6 ~ 2e-7 (rotations add smooth terms of the
  // same order); rounding ~1e-11.
  for (double t : {0.8, 1.7, 2.4, 2.9, 4.1, 5.8}) checkDerivatives(f, t, 1e-4, 1e-6, 1e-6);
  // At a knot the third derivative jumps by J, so the central difference of a C2
  // quantity's rate errs by h |J| / 4 (first rates stay O(h^2)). With h = 1e-6 and
  // |J| <= ~400: <= 1e-4; rounding 1e-16 * 10 / 1e-6 = 1e-9.
  for (std::size_t i = 1; i + 1 < cfg.waypoints.size(); ++i) {
    checkDerivatives(f, cfg.waypoints[i].t, 1e-6, 1e-6, 1e-4);
  }
}

TEST_CASE("cameraOnBody derivatives for a body on a circle", "[trajectory][jacobian]") {
  // Body origin on a circle of radius rc, angle phi(t) = w t + k t^2 / 2, heading tangent
  // to the circle; the camera sits forward, to the left and up, pitched down.
  const double rc = 4.0, w = 0.6, kacc = 0.15;
  const Vector3d mount(0.3, 0.2, 1.4);
  const double mount_pitch = -0.25;
  const StateFn f = [&](double t) {
    const double phi = w * t + 0.5 * kacc * t * t, dphi = w + kacc * t;
    const Vector2d u(std::cos(phi), std::sin(phi)), n(-std::sin(phi), std::cos(phi));
    const Vector2d p = rc * u, v = rc * dphi * n, a = rc * kacc * n - rc * dphi * dphi * u;
    return sim::cameraOnBody(t, p, phi + kPi / 2, v, dphi, a, kacc, mount, mount_pitch);
  };
  // |p'''| ~ rc w'^3 ~ 4 * 1.5^3 at t = 6: truncation 1e-8 * 14 / 6 ~ 2e-8.
  for (double t : {0.0, 1.1, 3.7, 6.0}) checkDerivatives(f, t, 1e-4, 1e-7, 1e-7);

  SECTION("geometry of the mount") {
    const sim::CameraState s = f(0.0);  // body at (rc, 0), heading +y
    CHECK_CLOSE(s.T_wc.t, Vector3d(rc - 0.2, 0.3, 1.4), 1e-14);
    CHECK_CLOSE(s.T_wc.R, sim::cameraRotationFromAngles(kPi / 2, mount_pitch, 0.0), 1e-15);
    CHECK(s.T_wc.R.col(2).z() < 0.0);  // pitched down
  }
}
