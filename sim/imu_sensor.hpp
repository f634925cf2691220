#pragma once
// sim::ImuSensor: a strapdown IMU rigidly mounted on the simulated camera. Its ideal readings
// come from the camera trajectory's exact derivatives (no numerical differentiation), its
// errors from white noise and random-walk biases in the continuous-time densities of the
// Kalibr / OpenVINS convention. Model, frames and formulas: docs/sensors.md.

#include <Eigen/Core>
#include <cstdint>

#include "sim/scenario.hpp"
#include "sim/trajectory.hpp"
#include "slam/estimator/sensor_event.hpp"
#include "slam/util/rng.hpp"

namespace sim {

/// The error-free readings of an IMU in its own frame I.
struct ImuIdeal {
  Eigen::Vector3d f_i = Eigen::Vector3d::Zero();      ///< specific force R_wi^T (a_i - g_w) [m/s^2]
  Eigen::Vector3d omega_i = Eigen::Vector3d::Zero();  ///< angular rate of I w.r.t. the world, in I [rad/s]
};

/// Ideal readings of an IMU mounted as `cfg` says on a camera in state `c`:
///   R_wi = R_wc R_ci,  a_i = a_c + R_wc (alpha_c x t_ci + omega_c x (omega_c x t_ci)),
///   f_i = R_wi^T (a_i - g_w) with g_w = [0, 0, -gravity],  omega_i = R_ci^T omega_c.
ImuIdeal idealImu(const CameraState& c, const ImuConfig& cfg);

/// Pose of the IMU frame in the world at camera pose T_wc: T_wi = T_wc (R_ci, t_ci).
slam::SE3 imuPose(const slam::SE3& T_wc, const ImuConfig& cfg);

/// One sample with its truth.
struct ImuReading {
  int sensor = 1;          ///< the IMU's sensor id
  bool velocity_output = false;  ///< ImuConfig::Output::Velocity: `velocity` is what the estimator gets
  slam::ImuSample sample;  ///< what the estimator gets (inertial output)
  slam::BodyVelocity velocity;  ///< what the estimator gets (velocity output)
  Eigen::Vector3d v_i = Eigen::Vector3d::Zero();  ///< true velocity of the IMU origin in the IMU frame [m/s]
  ImuIdeal ideal;          ///< the error-free readings
  slam::SE3 T_wi;          ///< true pose of the IMU frame (IMU to world)
  Eigen::Vector3d v_wi = Eigen::Vector3d::Zero();  ///< true velocity of the IMU origin, world frame [m/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< bias in this sample [m/s^2]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< [rad/s]
};

class ImuSensor {
 public:
  /// Streams "imu<id>/noise" and "imu<id>/bias" of (seed, run): adding an IMU changes no
  /// other stream's numbers.
  ImuSensor(const ImuConfig& cfg, std::uint64_t seed, std::uint64_t run);

  const ImuConfig& config() const { return cfg_; }
  /// Time of sample k: k / rate_hz [s] (not accumulated, so sample and frame times that are
  /// the same rational number compare equal).
  double sampleTime(std::int64_t k) const { return static_cast<double>(k) / cfg_.rate_hz; }
  /// Index of the next sample to take, and its time.
  std::int64_t nextIndex() const { return next_; }
  double nextTime() const { return sampleTime(next_); }

  /// Sample `nextIndex()` of the camera in state `c` at nextTime() (the caller evaluates the
  /// trajectory there). Draws, in order: 3 normals for the accelerometer noise (the linear
  /// velocity's with velocity output), 3 for the gyro (stream noise), then 3 + 3 for the bias
  /// random-walk step taken after the sample (stream bias), also when a density is 0.
  ImuReading sample(const CameraState& c);

 private:
  ImuConfig cfg_;
  slam::Rng noise_rng_, bias_rng_;
  Eigen::Vector3d accel_bias_, gyro_bias_;
  std::int64_t next_ = 0;
};

}  // namespace sim
