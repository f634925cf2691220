// The two-view static test of one feature: the epipolar residual of two observations with
// its first-order variance from both camera poses and both pixels, and the epipolar
// distance in pixels. Derivation: docs/projective.md.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/se3.hpp"

namespace slam {

/// Epipolar test of two observations of one feature (the usual two-view static test):
/// e = x2^T E x1 with x_i = K^{-1} [u_i v_i 1]^T and E = [t_21]x R_21 the essential matrix
/// of T_c2c1 = T_wc2^{-1} T_wc1; T = e^2 / var(e) with var from first-order propagation of
/// both poses' covariances (independent, POSE perturbation) and both pixels' noise; dof 1.
struct EpipolarTest {
  double T = NAN;            ///< test statistic, chi-square(1) for a static point
  int dof = 1;               ///< degrees of freedom
  double distance_px = NAN;  ///< distance of uv2 from the epipolar line of uv1 in image 2 [px]
  bool ok = false;           ///< false when var(e) is not positive and finite (no baseline)
};

/// The epipolar residual e = x2^T E x1, written in the world as e = d2 . ((t1 - t2) x d1)
/// with d_i = R_wci x_i, and its Jacobians: w.r.t. the POSE perturbations of T_wc1, T_wc2
/// and the pixels. It equals L1^T D L2 of the two viewing rays.
double epipolarResidual(const Pinhole& cam, const SE3& T_wc1, const Eigen::Vector2d& uv1,
                        const SE3& T_wc2, const Eigen::Vector2d& uv2,
                        Eigen::Matrix<double, 1, 6>* J_e_T1 = nullptr,
                        Eigen::Matrix<double, 1, 2>* J_e_uv1 = nullptr,
                        Eigen::Matrix<double, 1, 6>* J_e_T2 = nullptr,
                        Eigen::Matrix<double, 1, 2>* J_e_uv2 = nullptr);

/// The test; P1, P2 [m, rad] are the pose covariances, sigma_px [px] the standard deviation
/// of each pixel coordinate.
EpipolarTest epipolarTest(const Pinhole& cam, const SE3& T_wc1, const Mat6& P1,
                          const Eigen::Vector2d& uv1, const SE3& T_wc2, const Mat6& P2,
                          const Eigen::Vector2d& uv2, double sigma_px);

}  // namespace slam
