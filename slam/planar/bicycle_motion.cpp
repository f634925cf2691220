#include "slam/planar/bicycle_motion.hpp"

#include <cmath>

namespace slam {

Vec3 bicycleIncrement(double v, double gamma, double dt, double wheelbase, Mat32* J_d_u) {
  const double c = std::cos(gamma), s = std::sin(gamma);
  const double L = v * dt;
  const Vec3 d(L * c, L * s, L * s / wheelbase);
  if (J_d_u) {
    *J_d_u << dt * c, -L * s,  //
        dt * s, L * c,         //
        dt * s / wheelbase, L * c / wheelbase;
  }
  return d;
}

}  // namespace slam
