#pragma once
// The car-like (bicycle) vehicle of Bailey et al. ("Consistency of the EKF-SLAM algorithm",
// IROS 2006) written as a robot-frame increment, so that the planar filters propagate it with
// the odometry model they already have (odometryMotion): a forward speed v and a steer angle
// gamma held for dt move the pose by d = [v dt cos(gamma), v dt sin(gamma), v dt sin(gamma) / B],
// B the wheelbase. docs/planar-slam.md, section 11.

#include "slam/planar/planar_motion.hpp"

namespace slam {

/// Robot-frame increment of the bicycle model over one control interval (an Euler step, the
/// discretisation of Bailey's simulator): the reference point moves v dt along the steered
/// direction phi + gamma and the heading turns by v dt sin(gamma) / wheelbase:
///   d = [v dt cos(gamma), v dt sin(gamma), v dt sin(gamma) / wheelbase],
/// so odometryMotion(x, d) = [p + v dt [cos(phi + gamma), sin(phi + gamma)], phi + dphi].
/// v [m/s] (typical 3), gamma [rad] (|gamma| <= 30 deg), dt [s] (0.025), wheelbase [m] (4, > 0).
/// J_d_u = d d / d [v, gamma] (3 x 2).
Vec3 bicycleIncrement(double v, double gamma, double dt, double wheelbase, Mat32* J_d_u = nullptr);

}  // namespace slam
