#include "slam/detection/motion_compensation.hpp"

#include <Eigen/LU>

namespace slam::detection {

Eigen::Matrix3d rotationHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c1c0) {
  return K * R_c1c0 * K.inverse();  // K is upper triangular and well conditioned: a 3x3 inverse
}

Eigen::Matrix3d planeHomography(const Eigen::Matrix3d& K, const Eigen::Matrix3d& R_c1c0,
                                const Eigen::Vector3d& t_c1c0, const Eigen::Vector3d& n_c0, double d_c0) {
  return K * (R_c1c0 + t_c1c0 * n_c0.transpose() / d_c0) * K.inverse();
}

}  // namespace slam::detection
