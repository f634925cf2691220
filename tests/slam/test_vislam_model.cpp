// Tests of slam/vislam/stereo_model: the IMU pose prediction, the NEES mapping of the camera
// pose covariance, the stereo projection and the stereo triangulation, each Jacobian against a
// central difference taken with the filter's own perturbation (right Lie for the IMU pose), at
// ordinary and hard points: angles near 0 and pi, a landmark near the baseline, tiny disparity.
#include <catch2/catch.hpp>
#include <cmath>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/vislam/stereo_model.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/test_points.hpp"

using namespace slam;

namespace {

const double kPi = std::acos(-1.0);

struct LiePlusF {
  SE3 operator()(const SE3& T, const Eigen::VectorXd& xi) const { return liePlus(T, Vec6(xi)); }
};
struct LieMinusF {
  Eigen::VectorXd operator()(const SE3& Ta, const SE3& Tb) const { return lieMinus(Ta, Tb); }
};

// A KITTI-like rig: camera x right, y down, z forward on an IMU x forward, y left, z up, with
// an extra small rotation so that no axis is special.
StereoRig kittiLikeRig() {
  StereoRig r;
  r.fx = 721.5;
  r.fy = 718.0;
  r.cx = 609.6;
  r.cy = 172.9;
  r.b = 0.54;
  r.width = 1241;
  r.height = 376;
  Mat3 R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  r.T_imu_cam = SE3{R * so3Exp(Vec3(0.01, -0.02, 0.015)), Vec3(1.08, -0.32, 0.73)};
  return r;
}

// |A - B| <= tol (1 + max |B|) entry-wise: the numeric Jacobians of far points are large.
void checkRelative(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& numeric, double tol) {
  const double scale = 1.0 + numeric.cwiseAbs().maxCoeff();
  CHECK_MATRIX_NEAR(analytic, numeric, tol * scale);
}

std::vector<SE3> testPoses() {
  std::vector<SE3> out;
  slam_test::UniformSource rng(77);
  for (const Vec3& phi : slam_test::testRotationVectors()) out.push_back(SE3{so3Exp(phi), rng.vec3(-20, 20)});
  return out;
}

// World points at camera-frame positions p_c seen from IMU pose T_wi.
Vec3 worldOf(const StereoRig& rig, const SE3& T_wi, const Vec3& p_c) { return act(compose(T_wi, rig.T_imu_cam), p_c); }

// Camera-frame points: ordinary, close to the baseline (0.3 m ahead, between the cameras),
// tiny disparity (800 m ahead: d = 0.49 px), near the image border.
std::vector<Vec3> testCameraPoints(const StereoRig& rig) {
  return {Vec3(1.0, -0.5, 8.0), Vec3(0.27, 0.05, 0.3), Vec3(3.0, 1.0, 800.0),
          Vec3((0.0 - rig.cx) / rig.fx * 5.0, (375.0 - rig.cy) / rig.fy * 5.0, 5.0), Vec3(-2.0, 0.3, 2.5)};
}

}  // namespace

TEST_CASE("vislam prediction: the Jacobians of T exp(tau u^) in the right Lie perturbation", "[vislam][jacobian]") {
  slam_test::UniformSource rng(3);
  const double tau = 0.1;
  std::vector<Vec6> twists;
  for (double a : slam_test::hardAngles()) {
    Vec6 u;
    u << rng.vec3(-15, 15), a / tau * rng.unit3();  // tau |w| at each hard angle, up to pi
    twists.push_back(u);
  }
  for (const SE3& T : testPoses()) {
    for (const Vec6& u : twists) {
      Mat6 J_T, J_u;
      const SE3 next = predictImuPose(T, u, tau, &J_T, &J_u);
      CHECK_MATRIX_NEAR(next.matrix(), (T.matrix() * se3Exp(tau * u).matrix()), 1e-9);
      const auto f_T = [&](const SE3& X) { return predictImuPose(X, u, tau); };
      checkRelative(J_T, numericJacobian(f_T, T, 6, LiePlusF{}, LieMinusF{}), 1e-6);
      const auto f_u = [&](const Eigen::VectorXd& uu) { return predictImuPose(T, Vec6(uu), tau); };
      const Eigen::VectorXd u_dyn = u;
      checkRelative(J_u, numericJacobian(f_u, u_dyn, 6, EuclideanPlus{}, LieMinusF{}), 1e-6);
    }
  }
}

TEST_CASE("vislam prediction: Ad(exp(-tau u^)) equals the matrix exponential of -tau u-curlyhat", "[vislam][unit]") {
  slam_test::UniformSource rng(4);
  for (double a : {0.0, 1e-6, 0.3, 2.0, kPi - 1e-6}) {
    Vec6 xi;
    xi << rng.vec3(-3, 3), a * rng.unit3();
    // exp(C) by its series, enough terms for |C| < 10.
    const Mat6 C = -se3CurlyHat(xi);
    Mat6 E = Mat6::Identity(), term = Mat6::Identity();
    for (int k = 1; k < 80; ++k) {
      term = term * C / k;
      E += term;
    }
    CHECK_MATRIX_NEAR(se3Adjoint(inverse(se3Exp(xi))), E, 1e-9);
    Mat6 J;
    predictImuPose(SE3::Identity(), xi, 1.0, &J);
    CHECK_MATRIX_NEAR(J, E, 1e-9);
  }
}

TEST_CASE("vislam NEES mapping: the filter's IMU pose covariance into the camera pose convention", "[vislam][jacobian]") {
  const StereoRig rig = kittiLikeRig();
  const std::vector<SE3> extrinsics = {rig.T_imu_cam, SE3::Identity(),
                                       SE3{so3Exp(Vec3(0, 0, kPi - 1e-6)), Vec3(0.5, 2, -1)}};
  for (const SE3& T_ic : extrinsics) {
    for (const SE3& T : testPoses()) {
      // Input perturbed as the filter does (T exp(xi^)), output compared in the NEES
      // convention of the camera pose ([t_a - t_b ; Log(R_b^T R_a)]).
      const auto f = [&](const SE3& X) { return compose(X, T_ic); };
      checkRelative(cameraNeesJacobian(T, T_ic), numericJacobian(f, T, 6, LiePlusF{}, PoseMinus{}), 1e-6);
    }
  }
}

TEST_CASE("vislam NEES mapping: samples of the filter's error give the mapped camera covariance", "[vislam][statistical]") {
  // Test size: 20000 draws of xi ~ N(0, P) with P = diag(0.02^2 m^2, 0.01^2 rad^2), seed 11;
  // the sample covariance of the camera's NEES error must match J P J^T within 3 % of each sd
  // (the standard error of a variance from 20000 draws is 1 %; second-order terms are 1e-4).
  const StereoRig rig = kittiLikeRig();
  const SE3 T{so3Exp(Vec3(0.4, -1.2, 2.0)), Vec3(10, -3, 1)};
  Vec6 sd;
  sd << 0.02, 0.02, 0.02, 0.01, 0.01, 0.01;
  const Mat6 P = Vec6(sd.cwiseProduct(sd)).asDiagonal();
  const Mat6 J = cameraNeesJacobian(T, rig.T_imu_cam);
  const Mat6 expected = J * P * J.transpose();
  std::mt19937_64 gen(11);
  std::normal_distribution<double> n01;
  const SE3 T_wc = compose(T, rig.T_imu_cam);
  Mat6 sum = Mat6::Zero();
  const int draws = 20000;
  for (int k = 0; k < draws; ++k) {
    Vec6 xi;
    for (int i = 0; i < 6; ++i) xi(i) = sd(i) * n01(gen);
    const Vec6 e = poseMinus(compose(liePlus(T, xi), rig.T_imu_cam), T_wc);
    sum += e * e.transpose();
  }
  const Mat6 sample = sum / draws;
  const Vec6 s_expected = expected.diagonal().cwiseSqrt();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) CHECK(std::abs(sample(i, j) - expected(i, j)) <= 0.03 * s_expected(i) * s_expected(j));
}

TEST_CASE("vislam stereo projection: K_s pi(q) and its Jacobians at ordinary and hard points", "[vislam][jacobian]") {
  const StereoRig rig = kittiLikeRig();
  const Eigen::Matrix4d Ks = stereoMatrix(rig);
  for (const SE3& T : testPoses()) {
    for (const Vec3& p_c : testCameraPoints(rig)) {
      const Vec3 m = worldOf(rig, T, p_c);
      Mat46 J_T;
      Mat43 J_m;
      Vec3 pc_out;
      const Vec4 z = stereoProject(rig, T, m, &J_T, &J_m, &pc_out);
      CHECK_CLOSE(pc_out, p_c, 1e-9 * (1 + p_c.norm()));
      CHECK_CLOSE(cameraPoint(rig, T, m), p_c, 1e-9 * (1 + p_c.norm()));
      const Vec4 q(p_c.x(), p_c.y(), p_c.z(), 1.0);
      CHECK_CLOSE(z, Vec4(Ks * q / q.z()), 1e-8);
      CHECK(std::abs(z(0) - z(2) - rig.fx * rig.b / p_c.z()) < 1e-9);  // disparity fx b / depth
      const auto f_T = [&](const SE3& X) { return Eigen::VectorXd(stereoProject(rig, X, m)); };
      checkRelative(J_T, numericJacobian(f_T, T, 6, LiePlusF{}, EuclideanMinus{}, 1e-7), 1e-6);
      const auto f_m = [&](const Eigen::VectorXd& mm) { return Eigen::VectorXd(stereoProject(rig, T, Vec3(mm))); };
      checkRelative(J_m, numericJacobian(f_m, Eigen::VectorXd(m), 1e-6 * (1 + p_c.z())), 1e-6);
    }
  }
}

TEST_CASE("vislam stereo triangulation: the inverse of the projection and its Jacobians", "[vislam][jacobian]") {
  const StereoRig rig = kittiLikeRig();
  for (const SE3& T : testPoses()) {
    for (const Vec3& p_c : testCameraPoints(rig)) {
      const Vec3 m = worldOf(rig, T, p_c);
      const Vec4 z = stereoProject(rig, T, m);
      Mat34 J_z;
      Mat36 J_T;
      const Vec3 mt = stereoTriangulate(rig, T, z, &J_z, &J_T);
      CHECK_CLOSE(mt, m, 1e-8 * (1 + p_c.squaredNorm()));
      // Off the epipolar line (vL != vR) the row is their mean: differentiate there too.
      Vec4 z_off = z;
      z_off(1) += 0.7;
      z_off(3) -= 0.3;
      for (const Vec4& zz : {z, z_off}) {
        stereoTriangulate(rig, T, zz, &J_z, &J_T);
        const double d = zz(0) - zz(2);
        const auto f_z = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(stereoTriangulate(rig, T, Vec4(v))); };
        checkRelative(J_z, numericJacobian(f_z, Eigen::VectorXd(zz), 1e-4 * d), 1e-5);
        const auto f_T = [&](const SE3& X) { return Eigen::VectorXd(stereoTriangulate(rig, X, zz)); };
        checkRelative(J_T, numericJacobian(f_T, T, 6, LiePlusF{}, EuclideanMinus{}, 1e-7), 1e-6);
      }
      // The projection undoes it: J_z_m J_m_z = A^T-like identity on the image of the pixels.
      Mat43 J_zm;
      stereoProject(rig, T, mt, nullptr, &J_zm);
      stereoTriangulate(rig, T, z, &J_z, nullptr);
      CHECK_MATRIX_NEAR((J_z * J_zm), Mat3::Identity(), 1e-6);
    }
  }
}

TEST_CASE("vislam stereo rig: invalid rigs are named", "[vislam][unit]") {
  StereoRig r = kittiLikeRig();
  CHECK(validateStereoRig(r).empty());
  r.b = -0.5;
  CHECK(validateStereoRig(r).find("baseline") != std::string::npos);
  r = kittiLikeRig();
  r.T_imu_cam.R(0, 0) += 0.1;
  CHECK(validateStereoRig(r).find("T_imu_cam") != std::string::npos);
  r = kittiLikeRig();
  r.width = 0;
  CHECK(validateStereoRig(r).find("image size") != std::string::npos);
}

namespace {
// The left (world-frame) perturbation of the anchored model: T <- exp(xi^) T.
struct LeftPlusF {
  SE3 operator()(const SE3& T, const Eigen::VectorXd& xi) const { return compose(se3Exp(Vec6(xi)), T); }
};
}  // namespace

TEST_CASE("vislam anchored inverse depth: psi from stereo pixels, the world point, and their Jacobians", "[vislam][jacobian]") {
  const StereoRig rig = kittiLikeRig();
  for (const SE3& T : testPoses()) {
    const SE3 T_wa = compose(T, rig.T_imu_cam);
    for (const Vec3& p_c : testCameraPoints(rig)) {
      const Vec3 m = worldOf(rig, T, p_c);
      Vec4 z = stereoProject(rig, T, m);
      z(1) += 0.4;  // off the epipolar line: the row is the mean
      z(3) -= 0.4;
      Mat34 J_psi_z;
      const Vec3 psi = anchoredFromStereo(rig, z, &J_psi_z);
      CHECK_CLOSE(psi, Vec3(p_c.x() / p_c.z(), p_c.y() / p_c.z(), 1.0 / p_c.z()), 1e-9);
      const auto f_z = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(anchoredFromStereo(rig, Vec4(v))); };
      checkRelative(J_psi_z, numericJacobian(f_z, Eigen::VectorXd(z), 1e-3), 1e-9);
      // The world point, and it agrees with the triangulation from the same pixels.
      Mat36 J_m_A;
      Mat3 J_m_psi;
      const Vec3 mw = anchoredPoint(T_wa, psi, &J_m_A, &J_m_psi);
      CHECK_CLOSE(mw, stereoTriangulate(rig, T, z), 1e-8 * (1 + p_c.squaredNorm()));
      const auto f_A = [&](const SE3& X) { return Eigen::VectorXd(anchoredPoint(X, psi)); };
      checkRelative(J_m_A, numericJacobian(f_A, T_wa, 6, LeftPlusF{}, EuclideanMinus{}, 1e-7), 1e-6);
      const auto f_psi = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(anchoredPoint(T_wa, Vec3(v))); };
      checkRelative(J_m_psi, numericJacobian(f_psi, Eigen::VectorXd(psi), 1e-6 * psi(2)), 1e-5);
    }
  }
}

TEST_CASE("vislam anchored inverse depth: stereo projection from another pose, its Jacobians, and points at infinity", "[vislam][jacobian]") {
  const StereoRig rig = kittiLikeRig();
  slam_test::UniformSource rng(5);
  for (const SE3& T : testPoses()) {
    // The anchor: the camera of an earlier pose, up to 2 m and 0.3 rad away.
    const SE3 T_prev = compose(T, SE3{so3Exp(rng.vec3(-0.3, 0.3)), rng.vec3(-2, 2)});
    const SE3 T_wa = compose(T_prev, rig.T_imu_cam);
    std::vector<Vec3> psis;
    for (const Vec3& p_c : testCameraPoints(rig)) psis.push_back(Vec3(p_c.x() / p_c.z(), p_c.y() / p_c.z(), 1.0 / p_c.z()));
    psis.push_back(Vec3(0.1, -0.05, 0.0));  // a point at infinity: rho = 0
    for (const Vec3& psi : psis) {
      if (!(anchoredCameraRay(rig, T, T_wa, psi).z() > 0.05)) continue;  // behind or at the edge of the camera
      Mat46 J_T, J_A;
      Mat43 J_psi;
      const Vec4 z = stereoProjectAnchored(rig, T, T_wa, psi, &J_T, &J_A, &J_psi);
      if (psi(2) > 0.0) CHECK_CLOSE(z, stereoProject(rig, T, anchoredPoint(T_wa, psi)), 1e-7);
      else CHECK(std::abs(z(0) - z(2)) < 1e-9);  // no disparity at infinity
      CHECK_MATRIX_NEAR(J_T, Mat46(-J_A), 1e-12);
      const auto f_T = [&](const SE3& X) { return Eigen::VectorXd(stereoProjectAnchored(rig, X, T_wa, psi)); };
      checkRelative(J_T, numericJacobian(f_T, T, 6, LeftPlusF{}, EuclideanMinus{}, 1e-7), 1e-6);
      const auto f_A = [&](const SE3& X) { return Eigen::VectorXd(stereoProjectAnchored(rig, T, X, psi)); };
      checkRelative(J_A, numericJacobian(f_A, T_wa, 6, LeftPlusF{}, EuclideanMinus{}, 1e-7), 1e-6);
      const auto f_psi = [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(stereoProjectAnchored(rig, T, T_wa, Vec3(v))); };
      checkRelative(J_psi, numericJacobian(f_psi, Eigen::VectorXd(psi), 1e-7), 1e-5);
    }
  }
}
