// Tests of slam/geometry/viewing_ray: the ray passes through the camera centre and the
// back-projected pixel, its Jacobians match central differences in the pose perturbation
// and the pixel (also with the camera at the origin, the ray along an axis, pixels at the
// image border and rotations by pi), its covariance is the stated propagation, and a known
// point on the ray passes the point-on-line test at its chi-square(2) rate.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/geometry/viewing_ray.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/projective_test_util.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;

namespace {

const double kPi = std::acos(-1.0);

std::vector<SE3> hardPoses() {
  return {SE3::Identity(),                                          // at the origin, axis-aligned
          SE3{so3Exp(Vec3(0.0, 0.0, kPi)), Vec3::Zero()},           // rotation by pi
          SE3{so3Exp(Vec3(0.3, -1.2, 0.4)), Vec3(1.0, -2.0, 0.5)},  // ordinary
          SE3{so3Exp(Vec3(kPi, 0.0, 0.0)), Vec3(0.0, 0.0, 3.0)}};
}

std::vector<Vec2> hardPixels(const Pinhole& cam) {
  return {Vec2(cam.cx, cam.cy),  // ray along the optical axis
          Vec2(-0.5, -0.5), Vec2(cam.width - 0.5, cam.height - 0.5), Vec2(-0.5, cam.height - 0.5),
          Vec2(100.0, 400.0)};
}

}  // namespace

TEST_CASE("viewing ray joins the camera centre and the back-projected pixel", "[projective][unit]") {
  const Pinhole cam;
  for (const SE3& T : hardPoses()) {
    for (const Vec2& uv : hardPixels(cam)) {
      const UncertainLine L = viewingRay(cam, T, Mat6::Zero(), uv, 1.0);
      const Vec3 dir = T.R * backProject(cam, uv);
      CHECK_MATRIX_NEAR(L.L.head<3>(), dir, 1e-15);
      CHECK_MATRIX_NEAR(L.L.tail<3>(), T.t.cross(dir), 1e-15);
      CHECK(L.L.dot(plueckerDuality() * L.L) == Approx(0.0).margin(1e-14));
      // The centre and the point at depth 4 m both lie on it, and that point projects to uv.
      const Vec3 x = T.t + 4.0 * dir;
      Vec4 C, X;
      C << T.t, 1.0;
      X << x, 1.0;
      CHECK_MATRIX_NEAR(pointOnLineResidual(C, L.L), Vec4::Zero(), 1e-13);
      CHECK_MATRIX_NEAR(pointOnLineResidual(X, L.L), Vec4::Zero(), 1e-13);
      CHECK_MATRIX_NEAR(projectWorld(cam, T, x), uv, 1e-10);
    }
  }
}

TEST_CASE("viewing ray Jacobians match central differences", "[projective][jacobian]") {
  const Pinhole cam;
  for (const SE3& T : hardPoses()) {
    for (const Vec2& uv : hardPixels(cam)) {
      INFO("t = " << T.t.transpose() << ", uv = " << uv.transpose());
      Mat6 J_pose;
      Eigen::Matrix<double, 6, 2> J_uv;
      viewingRay(cam, T, Mat6::Zero(), uv, 1.0, &J_pose, &J_uv);
      const auto f_pose = [&](const SE3& Tp) -> Vec6 { return viewingRay(cam, Tp, Mat6::Zero(), uv, 1.0).L; };
      const auto f_uv = [&](const Vec2& u) -> Vec6 { return viewingRay(cam, T, Mat6::Zero(), u, 1.0).L; };
      CHECK_MATRIX_NEAR(J_pose, numericJacobianPose(f_pose, T), 1e-8);
      CHECK_MATRIX_NEAR(J_uv, numericJacobian(f_uv, uv, 1e-3), 1e-10);
    }
  }
}

TEST_CASE("viewing ray covariance is the first-order propagation", "[projective][unit]") {
  const Pinhole cam;
  const SE3 T{so3Exp(Vec3(0.3, -1.2, 0.4)), Vec3(1.0, -2.0, 0.5)};
  Mat6 P = slam_test::poseCov(0.01, 0.002);
  P(0, 4) = P(4, 0) = 1e-6;  // a position-rotation correlation
  const Vec2 uv(100.0, 400.0);
  Mat6 J_pose;
  Eigen::Matrix<double, 6, 2> J_uv;
  const UncertainLine L = viewingRay(cam, T, P, uv, 1.5, &J_pose, &J_uv);
  CHECK_MATRIX_NEAR(L.cov, J_pose * P * J_pose.transpose() + 2.25 * J_uv * J_uv.transpose(), 1e-18);
  CHECK_MATRIX_NEAR(L.cov, L.cov.transpose(), 0.0);
  // Every variation keeps a valid line: tangent to the Plücker quadric.
  CHECK_MATRIX_NEAR(L.cov * (plueckerDuality() * L.L), Vec6::Zero(), 1e-15);
}

TEST_CASE("a known point on a viewing ray passes at the chi-square(2) rate", "[projective][statistical]") {
  // N = 20000, seed 515: a landmark estimate with covariance (2-5 cm) on the ray of a noisy
  // pixel (1 px) seen from a noisy pose estimate (1 cm, 2 mrad).
  const Pinhole cam;
  slam::Rng rng(515);
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  std::vector<double> T;
  constexpr int kSamples = 20000;
  T.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, 1);
    SE3 T_est;
    Vec2 uv;
    slam_test::observe(rng, cam, s.T_wc[0], s.p_w, 1.0, P, &T_est, &uv);
    const Mat3 S = slam_test::randomCov3(rng, 0.02, 0.05);
    const UncertainPoint X = euclideanPoint(s.p_w + slam_test::gaussian<3>(rng, S), S);
    const IncidenceTest t = pointOnLine(X, viewingRay(cam, T_est, P, uv, 1.0));
    REQUIRE(t.ok);
    T.push_back(t.T);
  }
  slam_test::checkChiSquare(T, 2);
}
