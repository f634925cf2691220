#pragma once
// Helpers shared by the planar tests (slam/planar).
#include <Eigen/Core>

#include "slam/planar/planar_motion.hpp"

namespace slam_test {

// Output differences with the angle component wrapped, so a Jacobian at heading pi (where the
// output jumps from pi to -pi) is differentiated as the continuous function it is.
struct WrapMinus {
  int angle_index;
  template <class Y>
  Eigen::VectorXd operator()(const Y& a, const Y& b) const {
    Eigen::VectorXd d = a - b;
    d(angle_index) = slam::wrapAngle(d(angle_index));
    return d;
  }
};

}  // namespace slam_test
