// Tests of slam/geometry/ray_bundle: noise-free rays meet at the point with T = 0, the
// failure reasons (too few, parallel, poorly conditioned rays), and on simulated viewing
// rays of a static point (f = 500 px, 640 x 480, point 3-8 m away, baselines 0.2-1 m,
// 1 px noise, with and without pose covariance) T follows chi-square(2n - 3) for n = 3 and
// n = 6; a point moving 0.3 m between the rays is rejected. N = 20000 per case, fixed seeds.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/ray_bundle.hpp"
#include "slam/geometry/viewing_ray.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/projective_test_util.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;

namespace {

// Viewing rays of x_w(i) (the point seen by camera i) from noisy pixels and pose estimates.
template <class PointOf>
std::vector<UncertainLine> noisyRays(slam::Rng& rng, const Pinhole& cam, const slam_test::RayScene& s,
                                     const Mat6& P, double sigma_px, PointOf x_w) {
  std::vector<UncertainLine> rays;
  for (size_t i = 0; i < s.T_wc.size(); ++i) {
    SE3 T_est;
    Vec2 uv;
    slam_test::observe(rng, cam, s.T_wc[i], x_w(static_cast<int>(i)), sigma_px, P, &T_est, &uv);
    rays.push_back(viewingRay(cam, T_est, P, uv, sigma_px));
  }
  return rays;
}

void runChiSquare(int n, const Mat6& P, std::uint64_t seed) {
  const Pinhole cam;
  slam::Rng rng(seed);
  constexpr int kSamples = 20000;
  std::vector<double> T;
  T.reserve(kSamples);
  int max_iterations = 0;
  for (int k = 0; k < kSamples; ++k) {
    const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, n);
    const RayBundleResult r = intersectRays(noisyRays(rng, cam, s, P, 1.0, [&](int) { return s.p_w; }));
    INFO("trial " << k << ": " << r.reason);
    REQUIRE(r.ok);
    REQUIRE(r.dof == 2 * n - 3);
    max_iterations = std::max(max_iterations, r.iterations);
    T.push_back(r.T);
  }
  INFO("n = " << n << ", seed " << seed << ", max iterations " << max_iterations);
  slam_test::checkChiSquare(T, 2 * n - 3);
}

}  // namespace

TEST_CASE("noise-free rays meet at the point with T = 0", "[projective][unit]") {
  const Pinhole cam;
  slam::Rng rng(1);
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  for (int n : {2, 3, 6}) {
    const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, n);
    std::vector<UncertainLine> rays;
    for (const SE3& T : s.T_wc) {
      // Unnormalised rays of different scales: the result must not care.
      UncertainLine L = viewingRay(cam, T, P, projectWorld(cam, T, s.p_w), 1.0);
      rays.push_back(UncertainLine{-3.0 * L.L, 9.0 * L.cov});
    }
    const RayBundleResult r = intersectRays(rays);
    INFO(r.reason);
    REQUIRE(r.ok);
    CHECK(r.reason.empty());
    CHECK(r.dof == 2 * n - 3);
    CHECK_MATRIX_NEAR(r.p_w, s.p_w, 1e-9);
    CHECK(r.T == Approx(0.0).margin(1e-12));
    CHECK(r.iterations >= 1);
    CHECK(r.condition >= 1.0);
    CHECK(r.cov.ldlt().isPositive());
  }
}

TEST_CASE("ray bundle reports why it fails", "[projective][unit]") {
  const Pinhole cam;
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  const SE3 A = SE3::Identity();
  SE3 B = A;
  B.t = Vec3(0.5, 0.0, 0.0);
  const Vec3 x(0.3, 0.2, 5.0);
  const UncertainLine La = viewingRay(cam, A, P, projectWorld(cam, A, x), 1.0);
  const UncertainLine Lb = viewingRay(cam, B, P, projectWorld(cam, B, x), 1.0);

  RayBundleResult r = intersectRays({La});
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("too few") != std::string::npos);
  CHECK(r.dof == -1);

  // Two parallel rays (the same pixel direction from two centres) meet only at infinity.
  const UncertainLine Lpar = viewingRay(cam, B, P, projectWorld(cam, A, x), 1.0);
  r = intersectRays({La, Lpar});
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("no finite intersection") != std::string::npos);

  // A baseline of 1 mm at 5 m: the depth is not determined to 1e8.
  SE3 C = A;
  C.t = Vec3(1e-3, 0.0, 0.0);
  RayBundleOptions strict;
  strict.max_condition = 1e6;
  r = intersectRays({La, viewingRay(cam, C, P, projectWorld(cam, C, x), 1.0)}, strict);
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("conditioning") != std::string::npos);
  CHECK(r.condition > 1e6);

  // Rays without covariance give no weights.
  r = intersectRays({viewingRay(cam, A, Mat6::Zero(), projectWorld(cam, A, x), 0.0), Lb});
  CHECK_FALSE(r.ok);
  CHECK(r.reason.find("singular covariance of ray 0") != std::string::npos);

  r = intersectRays({La, Lb});
  CHECK(r.ok);
  CHECK(r.dof == 1);
}

TEST_CASE("ray bundle T is chi-square(3) for 3 rays and pixel noise only", "[projective][statistical]") {
  runChiSquare(3, Mat6::Zero(), 31);
}
TEST_CASE("ray bundle T is chi-square(3) for 3 rays with pose covariance", "[projective][statistical]") {
  runChiSquare(3, slam_test::poseCov(0.01, 0.002), 32);
}
TEST_CASE("ray bundle T is chi-square(9) for 6 rays and pixel noise only", "[projective][statistical]") {
  runChiSquare(6, Mat6::Zero(), 61);
}
TEST_CASE("ray bundle T is chi-square(9) for 6 rays with pose covariance", "[projective][statistical]") {
  runChiSquare(6, slam_test::poseCov(0.01, 0.002), 62);
}

TEST_CASE("ray bundle rejects a point that moves 0.3 m between the rays", "[projective][statistical]") {
  // The point moves linearly by 0.3 m from the first ray to the last, across the plane of
  // the first two cameras and the point (a motion inside that plane is invisible to two
  // views). 1000 trials per n, seed 77, with pose covariance.
  const Pinhole cam;
  slam::Rng rng(77);
  const Mat6 P = slam_test::poseCov(0.01, 0.002);
  for (int n : {3, 6}) {
    const double threshold = slam_test::chiSquareQuantile(2 * n - 3, 0.95);
    int rejected = 0;
    std::vector<double> Ts;
    constexpr int kTrials = 1000;
    for (int k = 0; k < kTrials; ++k) {
      const slam_test::RayScene s = slam_test::makeRayScene(rng, cam, n);
      const auto x_w = [&](int i) -> Vec3 { return s.p_w + (0.3 * i / (n - 1)) * s.across; };
      const RayBundleResult r = intersectRays(noisyRays(rng, cam, s, P, 1.0, x_w));
      rejected += (r.ok && r.T > threshold) ? 1 : 0;
      if (r.ok) Ts.push_back(r.T);
    }
    REQUIRE(Ts.size() == static_cast<size_t>(kTrials));
    const double q10 = slam_test::sampleQuantile(Ts, 0.1), median = slam_test::sampleQuantile(Ts, 0.5);
    INFO("n = " << n << ": rejected " << rejected << " of " << kTrials << ", T 10 % quantile " << q10
                << ", median " << median << ", threshold " << threshold);
    CHECK(rejected >= 0.99 * kTrials);
    CHECK(median >= 10.0 * threshold);
  }
}
