#include "slam/detection/moving_object_mask.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "slam/detection/connected_objects.hpp"
#include "slam/detection/motion_compensation.hpp"

namespace slam::detection {

const char* compensationName(Compensation c) {
  switch (c) {
    case Compensation::kNone: return "none";
    case Compensation::kRotation: return "rotation";
    case Compensation::kGround: return "ground";
    case Compensation::kDepth: return "depth";
  }
  return "?";
}

bool parseCompensation(const std::string& name, Compensation* out) {
  for (Compensation c : {Compensation::kNone, Compensation::kRotation, Compensation::kGround, Compensation::kDepth})
    if (name == compensationName(c)) {
      *out = c;
      return true;
    }
  return false;
}

ImageU8 boxBlur(const ImageU8& in, int r) {
  if (r <= 0) return in;
  const int W = in.width, H = in.height, C = in.channels, n = 2 * r + 1;
  std::vector<int> rows(in.data.size());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int k = 0; k < C; ++k) {
        int sum = 0;
        for (int d = -r; d <= r; ++d) sum += in.data[(static_cast<std::size_t>(y) * W + std::clamp(x + d, 0, W - 1)) * C + k];
        rows[(static_cast<std::size_t>(y) * W + x) * C + k] = sum;
      }
  ImageU8 out(W, H, C);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int k = 0; k < C; ++k) {
        int sum = 0;
        for (int d = -r; d <= r; ++d) sum += rows[(static_cast<std::size_t>(std::clamp(y + d, 0, H - 1)) * W + x) * C + k];
        out.data[(static_cast<std::size_t>(y) * W + x) * C + k] = static_cast<std::uint8_t>((sum + n * n / 2) / (n * n));
      }
  return out;
}

LabelImage dilateSquare(const LabelImage& in, int r) {
  if (r <= 0) return in;
  const int W = in.width, H = in.height;
  LabelImage rows(W, H), out(W, H);
  for (int y = 0; y < H; ++y) {
    const std::uint8_t* src = &in.labels[static_cast<std::size_t>(y) * W];
    std::uint8_t* dst = &rows.labels[static_cast<std::size_t>(y) * W];
    int last = -1 - r;  // the last foreground column seen (scan left to right, then right to left)
    for (int x = 0; x < W; ++x) {
      if (src[x]) last = x;
      if (x - last <= r) dst[x] = 1;
    }
    last = W + r;
    for (int x = W - 1; x >= 0; --x) {
      if (src[x]) last = x;
      if (last - x <= r) dst[x] = 1;
    }
  }
  for (int x = 0; x < W; ++x) {
    int last = -1 - r;
    for (int y = 0; y < H; ++y) {
      if (rows.labels[static_cast<std::size_t>(y) * W + x]) last = y;
      if (y - last <= r) out.labels[static_cast<std::size_t>(y) * W + x] = 1;
    }
    last = H + r;
    for (int y = H - 1; y >= 0; --y) {
      if (rows.labels[static_cast<std::size_t>(y) * W + x]) last = y;
      if (last - y <= r) out.labels[static_cast<std::size_t>(y) * W + x] = 1;
    }
  }
  return out;
}

MovingObjectMask::MovingObjectMask(const Eigen::Matrix3d& K, const MovingObjectMaskOptions& options)
    : K_(K), options_(options), gmm_(options.gmm) {}

Eigen::Matrix3d MovingObjectMask::homography(const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc) const {
  const Eigen::Matrix3d R_cr = R_wc.transpose() * R_wr_;
  if (options_.compensation == Compensation::kNone) return Eigen::Matrix3d::Identity();
  // The ground z = 0 in reference-camera coordinates: n^T p_r = d with n = -R_wr^T e_z and d
  // the reference camera's height; p_c = R_cr p_r + R_wc^T (t_wr - t_wc). A camera at or below
  // the floor (a diverging estimate) has no such plane: rotation alone then.
  const double height = t_wr_.z();
  if (options_.compensation != Compensation::kGround || !(height > 1e-3)) return rotationHomography(K_, R_cr);
  const Eigen::Vector3d n_r = -R_wr_.transpose() * Eigen::Vector3d::UnitZ();
  return planeHomography(K_, R_cr, R_wc.transpose() * (t_wr_ - t_wc), n_r, height);
}

std::vector<Eigen::Vector2d> MovingObjectMask::depthMap(const std::vector<float>& depth, const Eigen::Matrix3d& R_wf,
                                                        const Eigen::Vector3d& t_wf, const Eigen::Matrix3d& R_wt,
                                                        const Eigen::Vector3d& t_wt) const {
  // p_t = R_tf p_f + t_tf with R_tf = R_wt^T R_wf, t_tf = R_wt^T (t_wf - t_wt); p_f = z K^-1 x.
  const Eigen::Matrix3d R_tf = R_wt.transpose() * R_wf;
  const Eigen::Vector3d t_tf = R_wt.transpose() * (t_wf - t_wt);
  const Eigen::Matrix3d A = K_ * R_tf * K_.inverse();  // the rotation part, in pixels
  const Eigen::Vector3d b = K_ * t_tf;
  const int W = reference_image_.width, H = reference_image_.height;
  std::vector<Eigen::Vector2d> map(static_cast<std::size_t>(W) * H);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const std::size_t q = static_cast<std::size_t>(r) * W + c;
      const double z = depth[q];
      // K p_t = z A x + b; at infinity (or no depth) only the rotation.
      const Eigen::Vector3d x = std::isfinite(z) && z > 0 ? Eigen::Vector3d(z * (A * Eigen::Vector3d(c, r, 1.0)) + b)
                                                          : Eigen::Vector3d(A * Eigen::Vector3d(c, r, 1.0));
      map[q] = x(2) > 0 ? Eigen::Vector2d(x(0) / x(2), x(1) / x(2)) : Eigen::Vector2d(nan, nan);
    }
  return map;
}

bool MovingObjectMask::inside(double u, double v) const {
  const long c = std::lround(u), r = std::lround(v);
  if (c < 0 || r < 0 || c >= dilated_.width || r >= dilated_.height) return false;
  return dilated_.labels[static_cast<std::size_t>(r) * dilated_.width + c] != 0;
}

const LabelImage& MovingObjectMask::process(const ImageU8& input, const Eigen::Matrix3d& R_wc,
                                            const Eigen::Vector3d& t_wc, const std::vector<float>* depth_m) {
  report_ = MaskFrameReport{};
  const ImageU8 image = boxBlur(boxBlur(input, options_.blur_px), options_.blur_px);
  const bool by_depth = options_.compensation == Compensation::kDepth;
  if (by_depth && (!depth_m || depth_m->size() != image.pixels()))
    throw std::invalid_argument("MovingObjectMask: compensation 'depth' needs a depth map of the image's size");
  const bool same_size = reference_image_.width == image.width && reference_image_.height == image.height &&
                         reference_image_.channels == image.channels;
  if (!have_reference_ || !same_size) {
    have_reference_ = true;
    report_.new_reference = true;
  } else if (options_.compensation != Compensation::kNone) {
    const double turned = Eigen::AngleAxisd(R_wr_.transpose() * R_wc).angle();
    const double moved = (t_wc - t_wr_).norm();
    if (turned > options_.new_reference_deg * M_PI / 180.0 || moved > options_.new_reference_m) {
      // The model is resampled once, into the new reference (nearest pixel); pixels the old
      // reference did not cover start without modes.
      if (by_depth) gmm_.warp(depthMap(*depth_m, R_wc, t_wc, R_wr_, t_wr_));
      else gmm_.warp(homography(R_wc, t_wc));
      report_.new_reference = true;
    }
  }
  if (report_.new_reference) {
    R_wr_ = R_wc;
    t_wr_ = t_wc;
    reference_image_ = image;
    if (by_depth) reference_depth_ = *depth_m;
  }
  // Where each reference pixel falls in the current frame, and each current pixel in the reference.
  std::vector<Eigen::Vector2d> ref_to_cur, cur_to_ref;
  if (report_.new_reference) {
    ref_to_cur = homographyMap(image.width, image.height, Eigen::Matrix3d::Identity());
  } else if (by_depth) {
    ref_to_cur = depthMap(reference_depth_, R_wr_, t_wr_, R_wc, t_wc);
    cur_to_ref = depthMap(*depth_m, R_wc, t_wc, R_wr_, t_wr_);
  } else {
    const Eigen::Matrix3d H_cur_ref = homography(R_wc, t_wc);
    ref_to_cur = homographyMap(image.width, image.height, H_cur_ref);
    cur_to_ref = homographyMap(image.width, image.height, H_cur_ref.inverse());
  }
  const ImageU8 warped = report_.new_reference ? image : remapImage(image, ref_to_cur);

  // Pixels without modes yet (a new model, or uncovered by the last change of reference) would
  // be foreground for want of a model, not because anything moves there: they are left out.
  const std::size_t n = image.pixels();
  std::vector<std::uint8_t> learnt(n, 0);
  if (gmm_.frames() > 0)
    for (std::size_t p = 0; p < n; ++p) learnt[p] = gmm_.modes(p) > 0;

  LabelImage ref_labels;
  if (options_.labelling == Labelling::kGmm) {
    ref_labels = gmm_.apply(warped);
  } else {
    gmm_.apply(warped, &costs_);
    dataTerm(costs_, options_.mrf, &data_);
    ref_labels = options_.labelling == Labelling::kIcm ? labelIcm(data_, options_.mrf) : cut_.solve(data_, options_.mrf);
  }

  // Keep the labels where the model had learnt and the current frame covers the reference
  // pixel; measure the registration error there.
  double sq = 0.0;
  long count = 0;
  const int W = image.width, Hh = image.height, C = image.channels;
  for (std::size_t p = 0; p < n; ++p) {
    const double u = ref_to_cur[p](0), v = ref_to_cur[p](1);
    const bool covered = u >= 0 && v >= 0 && u <= W - 1 && v <= Hh - 1;  // false for NaN
    if (!covered || !learnt[p]) ref_labels.labels[p] = 0;
    if (report_.new_reference || !covered || ref_labels.labels[p] || reference_labels_.labels[p]) continue;
    for (int k = 0; k < C; ++k) {
      const double d = static_cast<double>(warped.data[p * C + k]) - reference_image_.data[p * C + k];
      sq += d * d / C;
    }
    ++count;
  }
  report_.registration_pixels = count;
  report_.registration_rms = count > 0 ? std::sqrt(sq / count) : std::numeric_limits<double>::quiet_NaN();
  if (report_.new_reference) reference_labels_ = ref_labels;

  labels_ = report_.new_reference ? std::move(ref_labels) : remapLabels(ref_labels, cur_to_ref);
  if (options_.min_area_px > 0) {
    ObjectOptions oo;
    oo.min_area_px = options_.min_area_px;
    LabelImage kept;
    connectedObjects(labels_, oo, &kept);
    labels_ = std::move(kept);
  }
  report_.foreground_pixels = static_cast<long>(std::count(labels_.labels.begin(), labels_.labels.end(), 1));
  dilated_ = dilateSquare(labels_, options_.dilate_px);
  return labels_;
}

}  // namespace slam::detection
