// Tests of the classifier's correlated-ray machinery: intersectCorrelatedRays equals
// intersectRays for independent rays; with camera poses whose errors share a common part
// (as nearby SLAM poses do) the statistic with the joint covariance follows
// chi-square(2n - 3) while treating the rays as independent is conservative; MonoSlam's pose
// clones carry the camera's covariance and their joint covariance. N = 5000, seed 77.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/ray_bundle.hpp"
#include "slam/geometry/viewing_ray.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/projective_test_util.hpp"

using namespace slam;
using namespace slam_test;

TEST_CASE("intersectCorrelatedRays with a block-diagonal covariance equals intersectRays", "[classify][unit]") {
  const Pinhole cam;
  Rng rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const RayScene s = makeRayScene(rng, cam, 4);
    std::vector<UncertainLine> rays;
    std::vector<Vec6> L;
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(24, 24);
    for (int i = 0; i < 4; ++i) {
      SE3 T;
      Eigen::Vector2d uv;
      observe(rng, cam, s.T_wc[static_cast<std::size_t>(i)], s.p_w, 1.0, poseCov(0.01, 0.002), &T, &uv);
      rays.push_back(viewingRay(cam, T, poseCov(0.01, 0.002), uv, 1.0));
      L.push_back(rays.back().L);
      cov.block<6, 6>(6 * i, 6 * i) = rays.back().cov;
    }
    const RayBundleResult a = intersectRays(rays), b = intersectCorrelatedRays(L, cov);
    REQUIRE(a.ok);
    REQUIRE(b.ok);
    CHECK(b.dof == a.dof);
    CHECK(b.T == Approx(a.T).epsilon(1e-8).margin(1e-10));
    CHECK((b.p_w - a.p_w).norm() < 1e-8 * (1.0 + a.p_w.norm()));
  }
}

TEST_CASE("correlated pose errors: the joint covariance keeps the ray-bundle test chi-square", "[classify][statistical]") {
  // Three cameras whose pose errors are a common part (1 cm, 5 mrad) plus an own part (1 mm,
  // 0.5 mrad), 1 px pixel noise. With the joint covariance T ~ chi-square(3): mean and the
  // 5% tail in their 99.9% bands. With each ray's own (marginal) covariance only, the common
  // error is counted as if it moved the rays apart: the mean falls far below 3.
  const Pinhole cam;
  Rng rng(77);
  const Mat6 Pc = poseCov(0.01, 0.005), Pi = poseCov(0.001, 0.0005);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(18, 18);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) P.block<6, 6>(6 * i, 6 * j) = Pc;
    P.block<6, 6>(6 * i, 6 * i) += Pi;
  }
  const Eigen::MatrixXd Lchol = P.llt().matrixL();
  std::vector<double> joint, marginal;
  for (int trial = 0; trial < 5000; ++trial) {
    const RayScene s = makeRayScene(rng, cam, 3);
    Eigen::VectorXd z(18);
    for (int k = 0; k < 18; ++k) z(k) = rng.normal();
    const Eigen::VectorXd tau = Lchol * z;
    std::vector<Vec6> L;
    std::vector<UncertainLine> own;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(18, 18), cov_pix = Eigen::MatrixXd::Zero(18, 18);
    for (int i = 0; i < 3; ++i) {
      const SE3& Tt = s.T_wc[static_cast<std::size_t>(i)];
      const Eigen::Vector2d uv = projectWorld(cam, Tt, s.p_w) + Eigen::Vector2d(rng.normal(), rng.normal());
      const SE3 Te = posePlus(Tt, -Vec6(tau.segment<6>(6 * i)));
      Mat6 Jp;
      Eigen::Matrix<double, 6, 2> Ju;
      L.push_back(viewingRay(cam, Te, Mat6::Zero(), uv, 0.0, &Jp, &Ju).L);
      J.block<6, 6>(6 * i, 6 * i) = Jp;
      cov_pix.block<6, 6>(6 * i, 6 * i) = Ju * Ju.transpose();
      own.push_back(viewingRay(cam, Te, Mat6(P.block<6, 6>(6 * i, 6 * i)), uv, 1.0));
    }
    const RayBundleResult a = intersectCorrelatedRays(L, J * P * J.transpose() + cov_pix);
    const RayBundleResult b = intersectRays(own);
    REQUIRE(a.ok);
    REQUIRE(b.ok);
    joint.push_back(a.T);
    marginal.push_back(b.T);
  }
  checkChiSquare(joint, 3);
  double mean_marginal = 0.0;
  for (double t : marginal) mean_marginal += t / static_cast<double>(marginal.size());
  INFO("mean T with marginal covariances only: " << mean_marginal);
  CHECK(mean_marginal < 1.5);
}

TEST_CASE("pose clones carry the camera pose covariance and their correlations", "[classify][unit]") {
  Pinhole cam;
  MonoSlamOptions o;
  MonoSlam::InitialCamera ic;
  ic.sigma_position = 0.01;
  ic.sigma_orientation = 0.002;
  ic.v_w = Eigen::Vector3d(0.3, 0, 0);
  MonoSlam f(cam, o, ic);
  const int a = f.addPoseClone();
  std::vector<SE3> poses;
  Eigen::MatrixXd P;
  f.poseClones({a}, &poses, &P);
  const CameraEstimate c0 = f.camera();
  CHECK((P - c0.P_pose).norm() < 1e-12 * c0.P_pose.norm());
  CHECK((poses[0].t - c0.T_wc.t).norm() < 1e-15);
  f.predict(0.5);
  const int b = f.addPoseClone();
  CHECK(f.poseCloneCount() == 2);
  f.poseClones({a, b}, &poses, &P);
  REQUIRE(P.rows() == 12);
  // The clone of the earlier pose kept its value and covariance through the prediction;
  // the later one is the predicted camera, correlated with the earlier through the motion.
  CHECK((poses[0].t - c0.T_wc.t).norm() < 1e-15);
  CHECK((P.topLeftCorner<6, 6>() - c0.P_pose).norm() < 1e-12 * c0.P_pose.norm());
  CHECK((P.bottomRightCorner<6, 6>() - f.camera().P_pose).norm() < 1e-12 * f.camera().P_pose.norm());
  CHECK(P.topRightCorner<6, 6>().norm() > 0.1 * c0.P_pose.norm());
  CHECK((P - P.transpose()).norm() == 0.0);
  CHECK(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P).eigenvalues().minCoeff() > -1e-15);
  f.removePoseClone(a);
  CHECK(f.poseCloneCount() == 1);
}
