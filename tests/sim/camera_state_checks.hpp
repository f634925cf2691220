#pragma once
// Checks shared by the trajectory, hand-shake and process-model motion tests: a camera state's
// rates against central differences of its pose, and the orbit the perturbation tests compose on.
#include <catch2/catch.hpp>
#include <Eigen/Core>
#include <functional>

#include "sim/trajectory.hpp"
#include "slam/geometry/so3.hpp"
#include "tests/slam/matrix_match.hpp"

namespace slambot_test {

using StateFn = std::function<sim::CameraState(double)>;

/// Compares v, a, omega, alpha of f(t) with central differences of step h:
/// v ~ (p(t+h) - p(t-h)) / 2h, a ~ (v(t+h) - v(t-h)) / 2h,
/// omega ~ Log(R(t-h)^T R(t+h)) / 2h, alpha ~ (omega(t+h) - omega(t-h)) / 2h.
/// Where the functions are smooth each difference errs by h^2/6 times a third derivative,
/// plus a rounding error of about 1e-16 |value| / h. Tolerances: tol_first for v and omega,
/// tol_second for a and alpha.
inline void checkDerivatives(const StateFn& f, double t, double h, double tol_first, double tol_second) {
  const sim::CameraState s = f(t), sp = f(t + h), sm = f(t - h);
  INFO("t = " << t << ", h = " << h);
  CHECK_CLOSE(s.v_w, ((sp.T_wc.t - sm.T_wc.t) / (2 * h)).eval(), tol_first);
  CHECK_CLOSE(s.a_w, ((sp.v_w - sm.v_w) / (2 * h)).eval(), tol_second);
  const Eigen::Vector3d omega_num = slam::so3Log(sm.T_wc.R.transpose() * sp.T_wc.R) / (2 * h);
  CHECK_CLOSE(s.omega_c, omega_num, tol_first);
  CHECK_CLOSE(s.alpha_c, ((sp.omega_c - sm.omega_c) / (2 * h)).eval(), tol_second);
}

/// The orbit the hand-shake and process-model tests perturb.
inline sim::TrajectoryConfig perturbedOrbitConfig() {
  sim::TrajectoryConfig cfg;
  cfg.type = sim::TrajectoryConfig::Type::Orbit;
  cfg.center = Eigen::Vector3d(0.0, 0.5, 1.0);
  cfg.radius = 2.5;
  cfg.height = 1.6;
  cfg.angular_rate = 0.5;
  cfg.start_angle = -0.4;
  return cfg;
}

}  // namespace slambot_test
