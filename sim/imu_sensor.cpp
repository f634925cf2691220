#include "sim/imu_sensor.hpp"

#include <cmath>
#include <string>

namespace sim {

ImuIdeal idealImu(const CameraState& c, const ImuConfig& cfg) {
  const Eigen::Matrix3d& R_wc = c.T_wc.R;
  const Eigen::Vector3d& w = c.omega_c;
  const Eigen::Vector3d a_i = c.a_w + R_wc * (c.alpha_c.cross(cfg.t_ci) + w.cross(w.cross(cfg.t_ci)));
  const Eigen::Matrix3d R_wi = R_wc * cfg.R_ci;
  ImuIdeal out;
  out.f_i = R_wi.transpose() * (a_i - Eigen::Vector3d(0.0, 0.0, -cfg.gravity));
  out.omega_i = cfg.R_ci.transpose() * w;
  return out;
}

slam::SE3 imuPose(const slam::SE3& T_wc, const ImuConfig& cfg) {
  slam::SE3 T_wi;
  T_wi.R = T_wc.R * cfg.R_ci;
  T_wi.t = T_wc.t + T_wc.R * cfg.t_ci;
  return T_wi;
}

ImuSensor::ImuSensor(const ImuConfig& cfg, std::uint64_t seed, std::uint64_t run)
    : cfg_(cfg),
      noise_rng_(seed, run, "imu" + std::to_string(cfg.id) + "/noise"),
      bias_rng_(seed, run, "imu" + std::to_string(cfg.id) + "/bias"),
      accel_bias_(cfg.accel_bias),
      gyro_bias_(cfg.gyro_bias) {}

ImuReading ImuSensor::sample(const CameraState& c) {
  ImuReading r;
  r.sensor = cfg_.id;
  r.ideal = idealImu(c, cfg_);
  r.T_wi = imuPose(c.T_wc, cfg_);
  r.v_wi = c.v_w + c.T_wc.R * c.omega_c.cross(cfg_.t_ci);
  r.v_i = r.T_wi.R.transpose() * r.v_wi;
  r.accel_bias = accel_bias_;
  r.gyro_bias = gyro_bias_;
  // Discrete white noise of a continuous density sigma: sd = sigma / sqrt(dt) = sigma sqrt(rate).
  const double sd_a = cfg_.accel_noise_density * std::sqrt(cfg_.rate_hz);
  const double sd_g = cfg_.gyro_noise_density * std::sqrt(cfg_.rate_hz);
  Eigen::Vector3d n_a, n_g;
  for (int i = 0; i < 3; ++i) n_a(i) = noise_rng_.normal();
  for (int i = 0; i < 3; ++i) n_g(i) = noise_rng_.normal();
  r.sample.t = nextTime();
  r.sample.accel_b = r.ideal.f_i + accel_bias_ + sd_a * n_a;
  r.sample.gyro_b = r.ideal.omega_i + gyro_bias_ + sd_g * n_g;
  if (cfg_.output == ImuConfig::Output::Velocity) {
    r.velocity_output = true;
    r.velocity.t = r.sample.t;
    r.velocity.v_b = r.v_i + cfg_.velocity_noise_density * std::sqrt(cfg_.rate_hz) * n_a;
    r.velocity.w_b = r.sample.gyro_b;
  }
  // Random walk over one sample period: step sd = sigma_rw sqrt(dt).
  const double dt = 1.0 / cfg_.rate_hz;
  const double sd_ba = cfg_.accel_random_walk * std::sqrt(dt);
  const double sd_bg = cfg_.gyro_random_walk * std::sqrt(dt);
  for (int i = 0; i < 3; ++i) accel_bias_(i) += sd_ba * bias_rng_.normal();
  for (int i = 0; i < 3; ++i) gyro_bias_(i) += sd_bg * bias_rng_.normal();
  ++next_;
  return r;
}

}  // namespace sim
