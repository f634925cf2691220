// slam/geometry/plane_warp: the plane-induced homography transfers pixels as ray-plane
// intersection and reprojection do, and its local affine part is that transfer's Jacobian
// (central differences).
#include <catch2/catch.hpp>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/geometry/plane_warp.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/util/rng.hpp"

using namespace slam;

namespace {

// Pixel uv of view 1 -> the plane point on its ray -> pixel in view 2.
Eigen::Vector2d transfer(const Pinhole& cam, const SE3& T1, const SE3& T2, const Vec3& p, const Vec3& n,
                         const Eigen::Vector2d& uv) {
  const Vec3 ray = T1.R * backProject(cam, uv);
  const double s = n.dot(p - T1.t) / n.dot(ray);
  return projectWorld(cam, T2, T1.t + s * ray);
}

}  // namespace

TEST_CASE("planeInducedAffine is the Jacobian of the plane-induced pixel transfer", "[geometry][jacobian]") {
  Pinhole cam;
  Rng rng(41);
  for (int trial = 0; trial < 50; ++trial) {
    SE3 T1, T2;
    T1.R = so3Exp(Vec3(0.1 * rng.normal(), 0.1 * rng.normal(), 0.1 * rng.normal()));
    T1.t = Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.2;
    T2.R = T1.R * so3Exp(Vec3(0.2 * rng.normal(), 0.2 * rng.normal(), 0.2 * rng.normal()));
    T2.t = T1.t + Vec3(rng.normal(), rng.normal(), rng.normal()) * 0.3;
    const Eigen::Vector2d uv1(100 + 440 * rng.uniform(), 80 + 320 * rng.uniform());
    const Vec3 p = T1.t + (2.0 + 4.0 * rng.uniform()) * (T1.R * backProject(cam, uv1));
    const Vec3 n = (T1.t - p).normalized() + 0.3 * Vec3(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Matrix3d H = planeHomography(cam, T1, T2, p, n);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d q = uv1 + Eigen::Vector2d(20 * rng.normal(), 20 * rng.normal());
      const Eigen::Vector3d y = H * q.homogeneous();
      CHECK((y.head<2>() / y.z() - transfer(cam, T1, T2, p, n, q)).norm() < 1e-6);
    }
    const Eigen::Matrix2d A = planeInducedAffine(cam, T1, T2, p, n, uv1);
    const Eigen::MatrixXd J = numericJacobian([&](const Eigen::Vector2d& u) { return transfer(cam, T1, T2, p, n, u); }, uv1, 1e-4);
    CHECK((A - J).norm() < 1e-6 * (1.0 + J.norm()));
  }
  // The same view: the identity.
  SE3 T;
  const Eigen::Matrix2d I = planeInducedAffine(cam, T, T, Vec3(0, 0, 3), Vec3(0, 0, -1), Eigen::Vector2d(300, 200));
  CHECK((I - Eigen::Matrix2d::Identity()).norm() < 1e-12);
}
