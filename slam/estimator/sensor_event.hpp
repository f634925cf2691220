#pragma once
// What sensors give an estimator, as one time-ordered stream of events: camera frames of
// feature measurements, grey images (for an estimator with its own front end), and the
// kinds that the coming estimators consume (stereo frames, IMU samples, planar range-bearing
// scans) plus a known pose from an external reference. Each event carries the id of the
// sensor it comes from, so that several cameras or IMUs can share a stream. The simulator,
// a recorded folder (`slambot replay`) and, later, real dataset readers all produce these.

#include <Eigen/Core>
#include <variant>
#include <vector>

#include "slam/core/frame.hpp"
#include "slam/core/gray_image.hpp"
#include "slam/geometry/se3.hpp"

namespace slam {

/// A grey image of a camera with the measurements another means gives alongside it (a known
/// target's fiducials, with their own ids). Pointers are valid during process() only.
struct ImageFrame {
  int index = 0;                                              ///< frame number, 0-based
  double t = 0.0;                                             ///< [s]
  const GrayImage* image = nullptr;                           ///< the image
  const std::vector<FeatureMeasurement>* fiducials = nullptr; ///< may be null: none
  /// The camera pose for the moving-object mask's motion compensation, given only by a mode that
  /// names its use of the truth (sensor.moving_mask.pose: true_camera); null: the estimate.
  const SE3* mask_pose = nullptr;
  /// Per pixel, the depth along the optical axis of the scene [m], for the mask's `depth`
  /// compensation; given only by a mode that names it (the rendered depth of a known scene).
  const std::vector<float>* mask_depth = nullptr;
};

/// One stereo observation of a landmark: left and right pixels [uL vL uR vR] of a rectified pair.
struct StereoFeature {
  int id = -1;
  Eigen::Vector4d z = Eigen::Vector4d::Zero();  ///< [px]
  double sigma = 1.0;                           ///< sd per pixel coordinate [px]
};

/// All stereo observations of one rectified stereo pair.
struct StereoFrame {
  int index = 0;
  double t = 0.0;
  std::vector<StereoFeature> features;
};

/// One IMU sample in the IMU (body) frame.
struct ImuSample {
  double t = 0.0;
  Eigen::Vector3d accel_b = Eigen::Vector3d::Zero();  ///< specific force [m/s^2]
  Eigen::Vector3d gyro_b = Eigen::Vector3d::Zero();   ///< angular rate [rad/s]
};

/// The body's linear and angular velocity in its own frame, u = [v; w] (wheel odometry, or the
/// IMU-rate velocity estimates of the KITTI-based visual-inertial course data): what the
/// visual-inertial EKF on SE(3) predicts with, T <- T exp(tau u^). Held until the next sample.
struct BodyVelocity {
  double t = 0.0;
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();  ///< linear velocity in the body frame [m/s]
  Eigen::Vector3d w_b = Eigen::Vector3d::Zero();  ///< angular velocity in the body frame [rad/s]
};

/// The odometry of a car-like (bicycle) vehicle: its measured forward speed and steering angle,
/// held until the next sample (zero-order hold), as Bailey et al.'s vehicle reports them. The
/// wheelbase that turns them into motion is the estimator's (docs/planar-slam.md, section 15).
/// A unicycle's odometry is a BodyVelocity with v_b = (v, 0, 0) and w_b = (0, 0, w).
struct SpeedSteer {
  double t = 0.0;
  double speed = 0.0;  ///< forward speed of the rear axle's centre [m/s]
  double steer = 0.0;  ///< steering angle of the front wheel, counter-clockwise positive [rad]
};

/// One return of a planar range-bearing sensor.
struct RangeBearing {
  int id = -1;                ///< landmark id (known association) or -1
  double range = 0.0;         ///< [m]
  double bearing = 0.0;       ///< [rad], counter-clockwise from the sensor's x axis
  double sigma_range = 0.1;   ///< [m]
  double sigma_bearing = 0.01;  ///< [rad]
};

/// One scan of a planar range-bearing sensor.
struct RangeBearingScan {
  int index = 0;
  double t = 0.0;
  std::vector<RangeBearing> returns;
};

/// The pose of a sensor from an external reference (ground truth, motion capture): what
/// an estimator that works on a known camera (bearing-only tracking on a known camera, the
/// `known_camera` experiments) takes instead of estimating it.
struct KnownPose {
  double t = 0.0;
  SE3 T_wc;  ///< sensor to world
};

/// The kind of an event, in the order of SensorEvent::data's alternatives.
enum class SensorKind { Camera, Image, Stereo, Imu, RangeBearing, KnownPose, BodyVelocity, SpeedSteer };

/// One event of the stream.
struct SensorEvent {
  double t = 0.0;  ///< [s]; the stream is ordered by t (ties keep the producer's order)
  int sensor = 0;  ///< sensor id
  std::variant<Frame, ImageFrame, StereoFrame, ImuSample, RangeBearingScan, KnownPose, BodyVelocity, SpeedSteer> data;

  SensorKind kind() const { return static_cast<SensorKind>(data.index()); }
};

/// Name of a sensor kind: "camera", "image", "stereo", "imu", "range_bearing", "known_pose",
/// "body_velocity", "speed_steer".
const char* sensorKindName(SensorKind k);

}  // namespace slam
