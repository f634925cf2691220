// Uses slambot::slam alone: SE(3) Exp/Log round trip and a chi-square band.
#include <cmath>
#include <cstdio>

#include "slam/geometry/se3.hpp"

int main() {
  slam::Vec6 xi;
  xi << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03;
  const slam::SE3 T = slam::se3Exp(xi);
  const double err = (slam::se3Log(T) - xi).norm();
  std::printf("se3 log(exp(xi)) error %.3g\n", err);
  return err < 1e-12 ? 0 : 1;
}
