#pragma once
// The models of the visual-inertial EKF on SE(3) (docs/vislam.md, "The estimator"): the IMU pose
// prediction with a body twist held over tau, the rectified stereo projection of a world point,
// its inverse (triangulation from one stereo observation), and the map from the filter's pose
// perturbation to the NEES convention of the camera pose. The filter perturbs the IMU pose on
// the RIGHT in the Lie algebra, T_true = T exp(xi^), xi = [rho ; phi] (translation first); every
// Jacobian here named J_<out>_T is w.r.t. that xi (unlike se3.hpp's pose perturbation).

#include <Eigen/Core>
#include <string>

#include "slam/geometry/se3.hpp"

namespace slam {

using Vec4 = Eigen::Vector4d;
using Mat34 = Eigen::Matrix<double, 3, 4>;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat46 = Eigen::Matrix<double, 4, 6>;
using Mat43 = Eigen::Matrix<double, 4, 3>;

/// A rectified stereo pair and where it sits on the IMU. The right camera is the left one
/// translated by b along the left camera's x axis; both share fx, fy, cx, cy.
struct StereoRig {
  double fx = 500.0;  ///< focal length, x [px]
  double fy = 500.0;  ///< focal length, y [px]
  double cx = 320.0;  ///< principal point, x [px]
  double cy = 240.0;  ///< principal point, y [px]
  double b = 0.5;     ///< baseline [m], > 0 (KITTI: 0.54)
  int width = 640;    ///< left image width [px] (the new-landmark grid spans it)
  int height = 480;   ///< left image height [px]
  /// Left camera to IMU: p_imu = T_imu_cam p_cam (the camera's pose in the IMU frame).
  SE3 T_imu_cam;
};

/// Empty if the rig is usable, else what is wrong (e.g. "baseline b must be > 0, got -1").
std::string validateStereoRig(const StereoRig& rig);

/// The 4x4 stereo matrix K_s = [fx 0 cx 0; 0 fy cy 0; fx 0 cx -fx b; 0 fy cy 0].
Eigen::Matrix4d stereoMatrix(const StereoRig& rig);

/// Lie-algebra helpers for twists xi = [rho ; phi]:
/// Ad(T) = [R, [t]x R ; 0, R], so that T exp(xi^) T^-1 = exp((Ad(T) xi)^).
Mat6 se3Adjoint(const SE3& T);
/// xi-curlyhat = [[phi]x, [rho]x ; 0, [phi]x]; exp(-tau u-curlyhat) = Ad(exp(-tau u^)).
Mat6 se3CurlyHat(const Vec6& xi);

/// The right Lie perturbation of the filter, T exp(xi^), and its inverse Log(Tb^-1 Ta).
SE3 liePlus(const SE3& T, const Vec6& xi);
Vec6 lieMinus(const SE3& Ta, const SE3& Tb);

/// Prediction T_next = T exp(tau u^), u = [v_b ; w_b] the body twist held over tau [s].
/// J_next_T = Ad(exp(-tau u^)) = exp(-tau u-curlyhat) (right perturbations of T and T_next);
/// J_next_u = tau Jr_SE3(tau u): how a perturbation of u moves T_next (right perturbation).
SE3 predictImuPose(const SE3& T_wi, const Vec6& u, double tau, Mat6* J_next_T = nullptr,
                   Mat6* J_next_u = nullptr);

/// J that maps the filter's IMU pose covariance (right Lie perturbation of T_wi) to the NEES
/// covariance of the camera pose T_wc = T_wi T_imu_cam ([dp ; dtheta] of se3.hpp):
///   J = diag(R_wc, I) Ad(T_imu_cam^-1),   P_pose = J P_T J^T.
Mat6 cameraNeesJacobian(const SE3& T_wi, const SE3& T_imu_cam);

/// Stereo pixels z = K_s pi(T_ci T_wi^-1 m_w) = [uL vL uR vR] of the world point m_w, with
/// T_ci = T_imu_cam^-1. Precondition: the point is in front of the camera (p_c.z > 0; the
/// caller checks *p_c first if it may not be). p_c: the point in the left camera frame.
/// J_z_T (4x6, right perturbation of T_wi), J_z_m (4x3).
Vec4 stereoProject(const StereoRig& rig, const SE3& T_wi, const Vec3& m_w, Mat46* J_z_T = nullptr,
                   Mat43* J_z_m = nullptr, Vec3* p_c = nullptr);

/// The point in the left camera frame of the IMU pose T_wi (what stereoProject projects).
Vec3 cameraPoint(const StereoRig& rig, const SE3& T_wi, const Vec3& m_w);

/// The world point seen at z = [uL vL uR vR] from the IMU pose T_wi: depth fx b / d with the
/// disparity d = uL - uR, the row from the mean (vL + vR) / 2 (the least-squares row of two
/// equally noisy ones). Precondition d > 0.
/// J_m_z (3x4), J_m_T (3x6, right perturbation of T_wi).
Vec3 stereoTriangulate(const StereoRig& rig, const SE3& T_wi, const Vec4& z, Mat34* J_m_z = nullptr,
                       Mat36* J_m_T = nullptr);

// Anchored inverse depth (docs/vislam.md, "Anchored inverse-depth landmarks"): a point is
// psi = [alpha, beta, rho] in the frame of an anchor camera pose T_wa (camera to world), the
// point p_a = [alpha, beta, 1] / rho. Scaled by rho, its position relative to a camera stays
// finite as rho -> 0 (a point at infinity), and one stereo observation from the anchor gives psi
// linearly in the pixels. The poses' errors are the left (world-frame) ones, T_true = exp(xi^) T.

/// psi of the stereo pixels z = [uL vL uR vR] seen from the anchor camera itself:
/// alpha = (uL - cx) / fx, beta = ((vL + vR) / 2 - cy) / fy, rho = (uL - uR) / (fx b). Linear.
Vec3 anchoredFromStereo(const StereoRig& rig, const Vec4& z, Mat34* J_psi_z = nullptr);

/// The world point T_wa ([alpha, beta, 1] / rho). Precondition rho != 0.
/// J_m_A (3x6, left perturbation of T_wa), J_m_psi (3x3).
Vec3 anchoredPoint(const SE3& T_wa, const Vec3& psi, Mat36* J_m_A = nullptr, Mat3* J_m_psi = nullptr);

/// rho times the point in the left camera of the IMU pose T_wi: R_cw (R_wa [alpha, beta, 1] +
/// rho (t_wa - t_wc)). Its z > 0 means in front of the camera, also for rho <= 0.
Vec3 anchoredCameraRay(const StereoRig& rig, const SE3& T_wi, const SE3& T_wa, const Vec3& psi);

/// Stereo pixels of the anchored point psi from the IMU pose T_wi. Precondition: in front of
/// the camera (anchoredCameraRay(...).z() > 0). J_z_T and J_z_A (4x6): left perturbations of T_wi
/// and T_wa (J_z_T = -J_z_A: moving both by one transform changes nothing); J_z_psi (4x3).
Vec4 stereoProjectAnchored(const StereoRig& rig, const SE3& T_wi, const SE3& T_wa, const Vec3& psi,
                           Mat46* J_z_T = nullptr, Mat46* J_z_A = nullptr, Mat43* J_z_psi = nullptr);

}  // namespace slam
