#pragma once
// A camera pose [r_wc ; q_wc] as one 7-vector and back, for numeric differentiation of the
// landmark models with respect to the camera (tests/slam/test_landmarks.cpp,
// tests/slam/test_particle_depth.cpp).

#include <Eigen/Core>

#include "slam/landmarks/landmark_model.hpp"

namespace slam_test {

inline Eigen::Matrix<double, 7, 1> camVector(const slam::CameraPoseQ& T) {
  Eigen::Matrix<double, 7, 1> c;
  c << T.r_wc, T.q_wc;
  return c;
}

inline slam::CameraPoseQ camPose(const Eigen::Matrix<double, 7, 1>& c) {
  slam::CameraPoseQ T;
  T.r_wc = c.head<3>();
  T.q_wc = c.tail<4>();
  return T;
}

}  // namespace slam_test
