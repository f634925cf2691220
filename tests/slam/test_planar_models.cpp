// The planar models (slam/planar/planar_motion, range_bearing) against central differences,
// at hard points: heading 0, +-pi, a turn of zero and around the series switch, a landmark
// straight ahead, straight behind (bearing exactly pi) and at the minimum range.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/planar_motion.hpp"
#include "slam/planar/range_bearing.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/planar_test_util.hpp"

using slam::Mat2;
using slam::Mat23;
using slam::Mat3;
using slam::Mat32;
using slam::Vec2;
using slam::Vec3;

namespace {

using slam_test::WrapMinus;

const std::vector<double> kHeadings = {0.0, 1e-7, M_PI, -M_PI, M_PI - 1e-9, 2.0, -1.3};

}  // namespace

TEST_CASE("wrapAngle maps every angle into the half-open interval from -pi to pi", "[planar][unit]") {
  CHECK(slam::wrapAngle(0.0) == 0.0);
  CHECK(slam::wrapAngle(M_PI) == M_PI);
  CHECK(slam::wrapAngle(-M_PI) == M_PI);
  CHECK(slam::wrapAngle(2.0 * M_PI) == Approx(0.0).margin(1e-15));
  CHECK(slam::wrapAngle(3.0 * M_PI) == Approx(M_PI));
  CHECK(slam::wrapAngle(-3.0 * M_PI) == Approx(M_PI));
  CHECK(slam::wrapAngle(M_PI + 0.25) == Approx(-M_PI + 0.25));
  CHECK(slam::wrapAngle(-M_PI - 0.25) == Approx(M_PI - 0.25));
  CHECK(slam::wrapAngle(1e3) == Approx(std::remainder(1e3, 2.0 * M_PI)));
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = slam::wrapAngle(a);
    CHECK(w > -M_PI);
    CHECK(w <= M_PI);
    CHECK(std::abs(std::remainder(w - a, 2.0 * M_PI)) < 1e-12);
  }
}

TEST_CASE("odometryMotion Jacobians match central differences", "[planar][jacobian]") {
  const std::vector<Vec3> increments = {Vec3(0.2, 0.0025, 0.025), Vec3(0.0, 0.0, 0.0), Vec3(-0.5, 0.1, 3.0),
                                        Vec3(0.3, -0.2, -M_PI)};
  for (double phi : kHeadings)
    for (const Vec3& d : increments) {
      const Vec3 x(1.5, -2.0, phi);
      Mat3 J_out_x, J_out_d;
      const Vec3 out = slam::odometryMotion(x, d, &J_out_x, &J_out_d);
      INFO("phi " << phi << " d " << d.transpose());
      CHECK(out(2) > -M_PI);
      CHECK(out(2) <= M_PI);
      const auto f_x = [&](const Vec3& xx) { return slam::odometryMotion(xx, d); };
      const auto f_d = [&](const Vec3& dd) { return slam::odometryMotion(x, dd); };
      const Eigen::MatrixXd N_out_x = slam::numericJacobian(f_x, x, 3, slam::EuclideanPlus{}, WrapMinus{2});
      const Eigen::MatrixXd N_out_d = slam::numericJacobian(f_d, d, 3, slam::EuclideanPlus{}, WrapMinus{2});
      CHECK_MATRIX_NEAR(J_out_x, N_out_x, 1e-8);
      CHECK_MATRIX_NEAR(J_out_d, N_out_d, 1e-8);
      // The structure the observability analysis relies on: J_out_x = [[I, J (p' - p)], [0, 1]].
      const Eigen::Vector2d column = J_out_x.block<2, 1>(0, 2);
      CHECK_MATRIX_NEAR(column, slam::perpMatrix() * (out.head<2>() - x.head<2>()), 1e-15);
    }
}

TEST_CASE("unicycleIncrement follows the arc and its Jacobian matches central differences", "[planar][jacobian]") {
  const double dt = 1.0;
  // Turns of zero, tiny, either side of the series switch at |a| = 1e-4, typical, large.
  for (double w : {0.0, 1e-7, -1e-5, 0.99e-4, 1.01e-4, 0.025, -1.0, 2.5}) {
    for (double v : {0.2, 0.0, -1.0}) {
      INFO("v " << v << " w " << w);
      Mat32 J;
      const Vec3 d = slam::unicycleIncrement(v, w, dt, &J);
      const auto f = [&](const Eigen::Vector2d& vw) { return slam::unicycleIncrement(vw(0), vw(1), dt); };
      CHECK_MATRIX_NEAR(J, slam::numericJacobian(f, Eigen::Vector2d(v, w)), 1e-8);
      // On the arc: the end point is at chord length |2 (v / w) sin(a / 2)| from the start.
      if (std::abs(w) > 1e-3) {
        CHECK(d.head<2>().norm() == Approx(std::abs(2.0 * v / w * std::sin(w * dt / 2.0))).margin(1e-14));
      }
      CHECK(d(2) == w * dt);
    }
  }
  // The series and the closed form agree across the switch.
  const Vec3 below = slam::unicycleIncrement(0.7, 0.999999e-4, 1.0);
  const Vec3 above = slam::unicycleIncrement(0.7, 1.000001e-4, 1.0);
  CHECK((below - above).norm() < 1e-9);
  // A straight line at w = 0.
  CHECK_MATRIX_NEAR(slam::unicycleIncrement(0.3, 0.0, 2.0), Vec3(0.6, 0.0, 0.0), 0.0);
}

TEST_CASE("rangeBearing Jacobians match central differences at hard points", "[planar][jacobian]") {
  // Offsets in the robot frame: straight ahead, straight behind (bearing pi), left, at the
  // minimum range, far and oblique.
  const std::vector<Vec2> offsets = {Vec2(3.0, 0.0), Vec2(-2.0, 0.0), Vec2(0.0, 1.0), Vec2(0.5, 0.0),
                                     Vec2(-0.3, -0.4), Vec2(4.0, 2.5)};
  for (double phi : kHeadings)
    for (const Vec2& q : offsets) {
      const Vec3 x(0.7, -1.1, phi);
      const Vec2 p_L = x.head<2>() + slam::rotation2(phi) * q;
      Mat23 J_z_xR;
      Mat2 J_z_pL;
      const Vec2 z = slam::rangeBearing(x, p_L, &J_z_xR, &J_z_pL);
      INFO("phi " << phi << " q " << q.transpose() << " z " << z.transpose());
      CHECK(z(0) == Approx(q.norm()));
      CHECK(std::abs(slam::wrapAngle(z(1) - std::atan2(q.y(), q.x()))) < 1e-12);
      CHECK(z(1) > -M_PI);
      CHECK(z(1) <= M_PI);
      const auto f_x = [&](const Vec3& xx) { return slam::rangeBearing(xx, p_L); };
      const auto f_l = [&](const Vec2& ll) { return slam::rangeBearing(x, ll); };
      const Eigen::MatrixXd N_z_xR = slam::numericJacobian(f_x, x, 3, slam::EuclideanPlus{}, WrapMinus{1});
      const Eigen::MatrixXd N_z_pL = slam::numericJacobian(f_l, p_L, 2, slam::EuclideanPlus{}, WrapMinus{1});
      CHECK_MATRIX_NEAR(J_z_xR, N_z_xR, 1e-7);
      CHECK_MATRIX_NEAR(J_z_pL, N_z_pL, 1e-7);
    }
}

TEST_CASE("landmarkFromRangeBearing inverts rangeBearing and its Jacobians match", "[planar][jacobian]") {
  const std::vector<Vec2> measurements = {Vec2(3.0, 0.0), Vec2(2.0, M_PI), Vec2(0.5, -M_PI / 2), Vec2(4.9, 2.0),
                                          Vec2(1.0, M_PI - 1e-9)};
  for (double phi : kHeadings)
    for (const Vec2& z : measurements) {
      const Vec3 x(-3.0, 2.0, phi);
      Mat23 J_pL_xR;
      Mat2 J_pL_z;
      const Vec2 p_L = slam::landmarkFromRangeBearing(x, z, &J_pL_xR, &J_pL_z);
      INFO("phi " << phi << " z " << z.transpose());
      const auto f_x = [&](const Vec3& xx) { return slam::landmarkFromRangeBearing(xx, z); };
      const auto f_z = [&](const Vec2& zz) { return slam::landmarkFromRangeBearing(x, zz); };
      CHECK_MATRIX_NEAR(J_pL_xR, slam::numericJacobian(f_x, x), 1e-8);
      CHECK_MATRIX_NEAR(J_pL_z, slam::numericJacobian(f_z, z), 1e-8);
      // Round trip, and the inverse Jacobians are the inverse of the forward ones.
      Mat23 J_z_xR;
      Mat2 J_z_pL;
      const Vec2 z_back = slam::rangeBearing(x, p_L, &J_z_xR, &J_z_pL);
      CHECK(z_back(0) == Approx(z(0)));
      CHECK(std::abs(slam::wrapAngle(z_back(1) - z(1))) < 1e-12);
      CHECK_MATRIX_NEAR(J_z_pL * J_pL_z, Mat2::Identity(), 1e-12);
      // h(x, g(x, z)) = z for every x: J_z_xR + J_z_pL J_pL_xR = 0.
      CHECK_MATRIX_NEAR(J_z_xR + J_z_pL * J_pL_xR, Mat23::Zero(), 1e-12);
    }
}

TEST_CASE("the range-bearing innovation wraps the bearing", "[planar][unit]") {
  const Vec2 nu = slam::rangeBearingInnovation(Vec2(2.0, M_PI - 0.01), Vec2(1.5, -M_PI + 0.01));
  CHECK(nu(0) == Approx(0.5));
  CHECK(nu(1) == Approx(-0.02));
  const Vec2 nu2 = slam::rangeBearingInnovation(Vec2(2.0, -M_PI + 0.01), Vec2(2.0, M_PI - 0.01));
  CHECK(nu2(1) == Approx(0.02));
}
