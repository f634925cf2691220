// Tests of slam/geometry/epipolar: the residual equals x2^T E x1 with E from the relative
// pose and L1^T D L2 of the two viewing rays (so T equals linesMeet's), the epipolar distance
// equals the distance to the line through two projected points of ray 1, every Jacobian
// matches central differences (also camera at the origin, ray along the axis, border
// pixels), and on simulated data T follows chi-square(1) with and without pose covariance
// (N = 20000, fixed seeds) while a point moving 0.3 m off the epipolar plane is rejected.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <vector>

#include "slam/geometry/epipolar.hpp"
#include "slam/geometry/numeric_diff.hpp"
#include "slam/geometry/viewing_ray.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/projective_test_util.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;

namespace {

struct TwoViews {
  SE3 T1, T2;
  Vec2 uv1, uv2;
};

// Two views at hard and ordinary configurations.
std::vector<TwoViews> testViews() {
  const Pinhole cam;
  std::vector<TwoViews> out;
  // Camera 1 at the origin looking along z, the point on its optical axis.
  SE3 T1 = SE3::Identity();
  SE3 T2{so3Exp(Vec3(0.0, -0.1, 0.0)), Vec3(0.5, 0.0, 0.0)};
  out.push_back({T1, T2, Vec2(cam.cx, cam.cy), projectWorld(cam, T2, Vec3(0.0, 0.0, 5.0))});
  // Border pixels (not on a common point: the residual is generic there).
  out.push_back({T1, T2, Vec2(-0.5, -0.5), Vec2(cam.width - 0.5, cam.height - 0.5)});
  // Ordinary poses from the simulated scene.
  slam::Rng rng(3);
  const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, 2);
  out.push_back({s.T_wc[0], s.T_wc[1], projectWorld(cam, s.T_wc[0], s.p_w) + Vec2(3.0, -2.0),
                 projectWorld(cam, s.T_wc[1], s.p_w)});
  return out;
}

}  // namespace

TEST_CASE("epipolar residual equals x2^T E x1 and the rays' L1^T D L2", "[projective][unit]") {
  const Pinhole cam;
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  for (const TwoViews& v : testViews()) {
    const double e = epipolarResidual(cam, v.T1, v.uv1, v.T2, v.uv2);
    const SE3 T21 = compose(inverse(v.T2), v.T1);
    const Mat3 E = hat(T21.t) * T21.R;
    CHECK(e == Approx(backProject(cam, v.uv2).dot(E * backProject(cam, v.uv1))).margin(1e-13));
    const UncertainLine L1 = viewingRay(cam, v.T1, P, v.uv1, 1.0);
    const UncertainLine L2 = viewingRay(cam, v.T2, P, v.uv2, 1.0);
    CHECK(e == Approx(linesMeetResidual(L1.L, L2.L)).margin(1e-13));
  }
}

TEST_CASE("epipolar T agrees with linesMeet of the viewing rays to first order", "[projective][unit]") {
  // The residuals are equal; the variances differ only by the radial part of the ray
  // covariances, which linesMeet removes by normalising and which enters var(e) multiplied
  // by e itself: a relative difference of the order of the noise, zero at e = 0. 1000 noisy
  // two-view observations (1 px, 1 cm, 2 mrad), seed 204.
  const Pinhole cam;
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  slam::Rng rng(204);
  double max_rel = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, 2);
    SE3 T1, T2;
    Vec2 uv1, uv2;
    slam_test::observe(rng, cam, s.T_wc[0], s.p_w, 1.0, P, &T1, &uv1);
    slam_test::observe(rng, cam, s.T_wc[1], s.p_w, 1.0, P, &T2, &uv2);
    const EpipolarTest t = epipolarTest(cam, T1, P, uv1, T2, P, uv2, 1.0);
    const IncidenceTest m = linesMeet(viewingRay(cam, T1, P, uv1, 1.0), viewingRay(cam, T2, P, uv2, 1.0));
    REQUIRE(t.ok);
    REQUIRE(m.ok);
    CHECK(t.dof == m.dof);
    max_rel = std::max(max_rel, std::abs(t.T - m.T) / std::max(m.T, 1e-300));
  }
  INFO("max relative difference " << max_rel);
  CHECK(max_rel < 1e-2);
}

TEST_CASE("epipolar distance is the pixel distance to the epipolar line", "[projective][unit]") {
  const Pinhole cam;
  for (const TwoViews& v : testViews()) {
    // The epipolar line of uv1: through the images of two points of ray 1 in camera 2.
    const Vec3 dir = v.T1.R * backProject(cam, v.uv1);
    const Vec2 a = projectWorld(cam, v.T2, v.T1.t + 2.0 * dir);
    const Vec2 b = projectWorld(cam, v.T2, v.T1.t + 9.0 * dir);
    const Vec2 n = Vec2(-(b - a).y(), (b - a).x()).normalized();
    const double expected = std::abs(n.dot(v.uv2 - a));
    const EpipolarTest t = epipolarTest(cam, v.T1, Mat6::Zero(), v.uv1, v.T2, Mat6::Zero(), v.uv2, 1.0);
    CHECK(t.distance_px == Approx(expected).epsilon(1e-9).margin(1e-9));
  }
  // The first view sees one point in both images: distance 0.
  const TwoViews v = testViews()[0];
  CHECK(epipolarTest(cam, v.T1, Mat6::Zero(), v.uv1, v.T2, Mat6::Zero(), v.uv2, 1.0).distance_px ==
        Approx(0.0).margin(1e-9));
}

TEST_CASE("epipolar residual Jacobians match central differences", "[projective][jacobian]") {
  const Pinhole cam;
  for (const TwoViews& v : testViews()) {
    Eigen::Matrix<double, 1, 6> J_T1, J_T2;
    Eigen::Matrix<double, 1, 2> J_uv1, J_uv2;
    epipolarResidual(cam, v.T1, v.uv1, v.T2, v.uv2, &J_T1, &J_uv1, &J_T2, &J_uv2);
    using R1 = Eigen::Matrix<double, 1, 1>;
    const auto f1 = [&](const SE3& T) { return R1(epipolarResidual(cam, T, v.uv1, v.T2, v.uv2)); };
    const auto f2 = [&](const SE3& T) { return R1(epipolarResidual(cam, v.T1, v.uv1, T, v.uv2)); };
    const auto g1 = [&](const Vec2& u) { return R1(epipolarResidual(cam, v.T1, u, v.T2, v.uv2)); };
    const auto g2 = [&](const Vec2& u) { return R1(epipolarResidual(cam, v.T1, v.uv1, v.T2, u)); };
    CHECK_MATRIX_NEAR(J_T1, numericJacobianPose(f1, v.T1), 1e-8);
    CHECK_MATRIX_NEAR(J_T2, numericJacobianPose(f2, v.T2), 1e-8);
    CHECK_MATRIX_NEAR(J_uv1, numericJacobian(g1, v.uv1, 1e-3), 1e-10);
    CHECK_MATRIX_NEAR(J_uv2, numericJacobian(g2, v.uv2, 1e-3), 1e-10);
  }
}

TEST_CASE("epipolar test without baseline or noise is not ok", "[projective][unit]") {
  const Pinhole cam;
  const SE3 T = SE3::Identity();
  const EpipolarTest t = epipolarTest(cam, T, Mat6::Zero(), Vec2(100, 100), T, Mat6::Zero(), Vec2(120, 90), 1.0);
  CHECK_FALSE(t.ok);
}

TEST_CASE("epipolar T is chi-square(1) for a static point", "[projective][statistical]") {
  // N = 20000 per case; seeds 201 (pixel noise 1 px only) and 202 (plus pose covariance
  // 1 cm, 2 mrad per camera).
  const Pinhole cam;
  for (const bool with_pose : {false, true}) {
    slam::Rng rng(with_pose ? 202 : 201);
    const Mat6 P = with_pose ? slam_test::poseCov(0.01, 0.002) : Mat6::Zero();
    constexpr int kSamples = 20000;
    std::vector<double> T;
    T.reserve(kSamples);
    for (int k = 0; k < kSamples; ++k) {
      const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, 2);
      SE3 T1, T2;
      Vec2 uv1, uv2;
      slam_test::observe(rng, cam, s.T_wc[0], s.p_w, 1.0, P, &T1, &uv1);
      slam_test::observe(rng, cam, s.T_wc[1], s.p_w, 1.0, P, &T2, &uv2);
      const EpipolarTest t = epipolarTest(cam, T1, P, uv1, T2, P, uv2, 1.0);
      REQUIRE(t.ok);
      T.push_back(t.T);
    }
    INFO("with pose covariance: " << with_pose);
    slam_test::checkChiSquare(T, 1);
  }
}

TEST_CASE("epipolar test rejects a point moving 0.3 m off the epipolar plane", "[projective][statistical]") {
  const Pinhole cam;
  slam::Rng rng(203);
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  const double threshold = slam_test::chiSquareQuantile(1, 0.95);
  int rejected = 0;
  std::vector<double> Ts;
  constexpr int kTrials = 1000;
  for (int k = 0; k < kTrials; ++k) {
    const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, 2);
    SE3 T1, T2;
    Vec2 uv1, uv2;
    slam_test::observe(rng, cam, s.T_wc[0], s.p_w, 1.0, P, &T1, &uv1);
    slam_test::observe(rng, cam, s.T_wc[1], Vec3(s.p_w + 0.3 * s.across), 1.0, P, &T2, &uv2);
    const EpipolarTest t = epipolarTest(cam, T1, P, uv1, T2, P, uv2, 1.0);
    rejected += (t.ok && t.T > threshold) ? 1 : 0;
    if (t.ok) Ts.push_back(t.T);
  }
  REQUIRE(Ts.size() == static_cast<size_t>(kTrials));
  const double q10 = slam_test::sampleQuantile(Ts, 0.1), median = slam_test::sampleQuantile(Ts, 0.5);
  INFO("rejected " << rejected << " of " << kTrials << ", T 10 % quantile " << q10 << ", median " << median
                   << ", threshold " << threshold);
  CHECK(rejected >= 0.99 * kTrials);
  CHECK(median >= 10.0 * threshold);
}
