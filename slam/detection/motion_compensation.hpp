#pragma once
// Camera-motion compensation of the background model: the homography that carries the pixels
// of the previous view into the current one, for a rotation alone (points at infinity) or for a
// dominant plane (the ground), from the camera's estimated motion; BackgroundGmm::warp applies
// it to the per-pixel mixtures. Pixel centres are at integer coordinates (slam::Pinhole).

#include <Eigen/Core>
#include <vector>

#include "slam/detection/image_u8.hpp"

namespace slam::detection {

/// H with x_1 ~ H x_0 for a point at infinity seen from camera 0 and camera 1:
/// H = K R_c1c0 K^-1, where R_c1c0 turns camera-0 coordinates into camera-1 coordinates.
Eigen::Matrix3d rotationHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c1c0);

/// H with x_1 ~ H x_0 for a point of the plane n_c0^T p_c0 = d_c0 (unit normal n_c0, distance
/// d_c0 > 0 from camera 0, both in camera-0 coordinates), when p_c1 = R_c1c0 p_c0 + t_c1c0:
/// H = K (R_c1c0 + t_c1c0 n_c0^T / d_c0) K^-1 (Hartley and Zisserman, 2nd ed., result 13.1).
Eigen::Matrix3d planeHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c1c0,
                                const Eigen::Vector3d& t_c1c0, const Eigen::Vector3d& n_c0, double d_c0);

/// The image `src` seen in another view: dst(x) = src(H_src_dst x), bilinear, coordinates
/// clamped to the image (so pixels the source does not cover repeat its border). Used to bring
/// each frame into a fixed reference view, where a static-camera background model runs: the
/// model is never resampled, so no sub-pixel error accumulates (resampling the model every
/// frame with BackgroundGmm::warp rounds each small motion to whole pixels).
ImageU8 warpImage(const ImageU8& src, const Eigen::Matrix3d& H_src_dst);

/// Labels of another view, nearest pixel: dst(x) = src(round(H_src_dst x)), 0 outside.
LabelImage warpLabels(const LabelImage& src, const Eigen::Matrix3d& H_src_dst);

/// The general forms of both, for any per-pixel correspondence (e.g. through a depth map):
/// dst pixel q samples src at source[q] (row-major, one per dst pixel of src's size; NaN: no
/// source). remapImage clamps to the image as warpImage does (NaN sampled at (0, 0)); remapLabels
/// gives 0 where the source is outside or NaN.
ImageU8 remapImage(const ImageU8& src, const std::vector<Eigen::Vector2d>& source);
LabelImage remapLabels(const LabelImage& src, const std::vector<Eigen::Vector2d>& source);
/// source[q] = H_src_dst x_q (dehomogenised) for every pixel of a width x height view.
std::vector<Eigen::Vector2d> homographyMap(int width, int height, const Eigen::Matrix3d& H_src_dst);

}  // namespace slam::detection
