#include "slam/geometry/plane_warp.hpp"

namespace slam {

Eigen::Matrix3d planeHomography(const Pinhole& cam, const SE3& T_wc1, const SE3& T_wc2, const Vec3& p_w,
                                const Vec3& n_w) {
  const Mat3 R21 = T_wc2.R.transpose() * T_wc1.R;
  const Vec3 t21 = T_wc2.R.transpose() * (T_wc1.t - T_wc2.t);
  const Vec3 n1 = T_wc1.R.transpose() * n_w;
  const double d1 = n1.dot(T_wc1.R.transpose() * (p_w - T_wc1.t));
  const Mat3 K = cam.K();
  return K * (R21 + t21 * n1.transpose() / d1) * K.inverse();
}

Eigen::Matrix2d planeInducedAffine(const Pinhole& cam, const SE3& T_wc1, const SE3& T_wc2, const Vec3& p_w,
                                   const Vec3& n_w, const Eigen::Vector2d& uv1) {
  const Eigen::Matrix3d H = planeHomography(cam, T_wc1, T_wc2, p_w, n_w);
  const Eigen::Vector3d y = H * uv1.homogeneous();
  const Eigen::Vector2d f = y.head<2>() / y.z();
  // d(y_12 / y_3)/d uv = (H_12,12 - f H_3,12) / y_3.
  return (H.topLeftCorner<2, 2>() - f * H.block<1, 2>(2, 0)) / y.z();
}

}  // namespace slam
