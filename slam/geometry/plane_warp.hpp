#pragma once
// The view change of a small planar patch between two pinhole views, for warping a saved
// template before it is searched for (MonoSLAM's patch warping, Davison et al., PAMI 2007,
// sec. 3.4: the feature's surface taken as a plane through its estimated point, facing the
// camera it was first seen from). docs/image-mode.md.

#include <Eigen/Core>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/se3.hpp"

namespace slam {

/// The homography H (3 x 3, up to scale) taking pixels of view 1 to pixels of view 2 for
/// points on the plane through p_w with normal n_w (world frame, need not be unit):
/// H = K (R_21 + t_21 n_1^T / d_1) K^-1 with X_2 = R_21 X_1 + t_21 and the plane
/// n_1^T X_1 = d_1 in camera 1. Precondition: the plane does not pass through camera 1's
/// centre (d_1 != 0).
Eigen::Matrix3d planeHomography(const Pinhole& cam, const SE3& T_wc1, const SE3& T_wc2, const Vec3& p_w,
                                const Vec3& n_w);

/// The local affine part of that homography at pixel uv1 of view 1: a small offset d around
/// uv1 appears as A d around its image in view 2 (the Jacobian of the pixel transfer).
Eigen::Matrix2d planeInducedAffine(const Pinhole& cam, const SE3& T_wc1, const SE3& T_wc2, const Vec3& p_w,
                                   const Vec3& n_w, const Eigen::Vector2d& uv1);

}  // namespace slam
