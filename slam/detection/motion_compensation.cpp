#include "slam/detection/motion_compensation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace slam::detection {

Eigen::Matrix3d rotationHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c1c0) {
  return K * R_c1c0 * K.inverse();  // K is upper triangular and well conditioned: a 3x3 inverse
}

Eigen::Matrix3d planeHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c1c0,
                                const Eigen::Vector3d& t_c1c0, const Eigen::Vector3d& n_c0, double d_c0) {
  return K * (R_c1c0 + t_c1c0 * n_c0.transpose() / d_c0) * K.inverse();
}

std::vector<Eigen::Vector2d> homographyMap(int width, int height, const Eigen::Matrix3d& H_src_dst) {
  std::vector<Eigen::Vector2d> map(static_cast<std::size_t>(width) * height);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const Eigen::Vector3d x = H_src_dst * Eigen::Vector3d(c, r, 1.0);
      map[static_cast<std::size_t>(r) * width + c] = Eigen::Vector2d(x(0) / x(2), x(1) / x(2));
    }
  return map;
}

ImageU8 remapImage(const ImageU8& src, const std::vector<Eigen::Vector2d>& source) {
  ImageU8 dst(src.width, src.height, src.channels);
  const int C = src.channels;
  for (int r = 0; r < src.height; ++r)
    for (int c = 0; c < src.width; ++c) {
      const Eigen::Vector2d& x = source[static_cast<std::size_t>(r) * src.width + c];
      double u = x(0), v = x(1);
      if (!std::isfinite(u) || !std::isfinite(v)) u = v = 0.0;
      u = std::clamp(u, 0.0, src.width - 1.0);
      v = std::clamp(v, 0.0, src.height - 1.0);
      const int u0 = std::min(static_cast<int>(u), src.width - 2 < 0 ? 0 : src.width - 2);
      const int v0 = std::min(static_cast<int>(v), src.height - 2 < 0 ? 0 : src.height - 2);
      const int u1 = std::min(u0 + 1, src.width - 1), v1 = std::min(v0 + 1, src.height - 1);
      const double a = u - u0, b = v - v0;
      for (int k = 0; k < C; ++k) {
        auto at = [&](int uu, int vv) { return static_cast<double>(src.data[(static_cast<std::size_t>(vv) * src.width + uu) * C + k]); };
        const double val = (1 - b) * ((1 - a) * at(u0, v0) + a * at(u1, v0)) + b * ((1 - a) * at(u0, v1) + a * at(u1, v1));
        dst.data[(static_cast<std::size_t>(r) * src.width + c) * C + k] = static_cast<std::uint8_t>(std::lround(val));
      }
    }
  return dst;
}

LabelImage remapLabels(const LabelImage& src, const std::vector<Eigen::Vector2d>& source) {
  LabelImage dst(src.width, src.height);
  for (std::size_t q = 0; q < dst.pixels(); ++q) {
    const double u = source[q](0), v = source[q](1);
    if (!(u >= -0.5 && u < src.width - 0.5 && v >= -0.5 && v < src.height - 0.5)) continue;
    dst.labels[q] = src.labels[static_cast<std::size_t>(std::lround(v)) * src.width + std::lround(u)];
  }
  return dst;
}

ImageU8 warpImage(const ImageU8& src, const Eigen::Matrix3d& H_src_dst) {
  return remapImage(src, homographyMap(src.width, src.height, H_src_dst));
}

LabelImage warpLabels(const LabelImage& src, const Eigen::Matrix3d& H_src_dst) {
  return remapLabels(src, homographyMap(src.width, src.height, H_src_dst));
}

}  // namespace slam::detection
