// The viewing ray of an image feature as an uncertain Plücker line: the join of the estimated
// camera centre and the point at infinity of the back-projected pixel, with its covariance
// from the camera-pose covariance and the pixel noise. Derivation: docs/projective.md.
#pragma once

#include <Eigen/Dense>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/projective.hpp"
#include "slam/geometry/se3.hpp"

namespace slam {

/// The viewing ray of pixel uv seen from camera pose T_wc: the line joining the camera
/// centre C = [t_wc ; 1] and the point at infinity D = [R_wc K^{-1} [u v 1]^T ; 0], so
/// L = [Lh ; L0] with Lh = R_wc K^{-1} [u v 1]^T (not normalised; callers may normalise)
/// and L0 = t_wc x Lh.
/// cov = J_L_pose P_pose J_L_pose^T + sigma_px^2 J_L_uv J_L_uv^T, with P_pose [m, rad] the
/// covariance of T_wc in the POSE perturbation [dp ; dtheta] and sigma_px [px] the standard
/// deviation of each pixel coordinate (independent of the pose).
/// J_L_pose = [0, -R [r]x ; -[Lh]x, -[t]x R [r]x] with r = K^{-1} [u v 1]^T;
/// J_L_uv = [R ; [t]x R] J_r_uv.
UncertainLine viewingRay(const Pinhole& cam, const SE3& T_wc, const Mat6& P_pose,
                         const Eigen::Vector2d& uv, double sigma_px,
                         Eigen::Matrix<double, 6, 6>* J_L_pose = nullptr,
                         Eigen::Matrix<double, 6, 2>* J_L_uv = nullptr);

}  // namespace slam
