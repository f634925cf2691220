// `slambot vislam`: the visual-inertial EKF on SE(3) (slam/vislam) run over a KITTI course
// dataset (.npz, sim/vislam/vislam_dataset.hpp), with dead reckoning on the same velocities
// beside it, and the files a researcher compares with KITTI's ground truth (docs/vislam.md,
// "Running it on KITTI").
#pragma once

#include <string>
#include <vector>

#include "sim/vislam/vislam_dataset.hpp"
#include "slam/vislam/vislam_ekf.hpp"

namespace sim {

struct VislamRunOptions {
  /// The filter's settings; `filter.mode` is what runs (slam, map on dead-reckoned poses, or
  /// dead_reckoning; localize needs a known map, which the course data has not).
  slam::VislamOptions filter;
  double pixel_sigma = 1.0;   ///< sd of each stereo pixel coordinate [px]
  int frames = -1;            ///< frames to run from the start; -1: all
  /// How a `cam_T_imu` file's extrinsic is read (docs/vislam.md, "The extrinsic of 0027.npz").
  /// `Mixed` (default): its rotation maps IMU to camera and its translation is the camera's
  /// position in the IMU frame, T_imu_cam = (R^T, t): KITTI's geometry (the IMU 1.1 m behind,
  /// 0.3 m left of and 0.7 m below the left camera) and, on KITTI 07, VI-SLAM's APE of 9.3 m
  /// against 22.3 m. `Rigid`: the matrix is a rigid transform, T_imu_cam = its inverse.
  /// `imu_T_cam` files are always read as stored.
  enum class CamTImu { Mixed, Rigid };
  CamTImu cam_t_imu = CamTImu::Mixed;
  /// The frame of an `imu_T_cam` file's velocities (docs/vislam.md, "The axes of 03.npz").
  /// `Flu` (default): they are forward-left-up, as the OXTS unit of KITTI-360 gives them, while
  /// the extrinsic's IMU frame (KITTI-360's calib_cam_to_pose) is forward-right-down: both
  /// velocities are rotated into it, (x, y, z) -> (x, -y, -z). `Stored`: taken in the extrinsic's
  /// frame as stored. `cam_T_imu` files' velocities are always taken as stored.
  enum class ImuTCamVelocities { Flu, Stored };
  ImuTCamVelocities imu_t_cam_velocities = ImuTCamVelocities::Flu;
  /// A constant gyro bias subtracted from every angular velocity sample (in the extrinsic's IMU
  /// frame, after the axes above) before the filter and dead reckoning see it.
  /// `None`: no correction. `Level`: the roll and pitch rate biases are the mean rates over the
  /// drive, the yaw bias 0: a road vehicle ends as level as it started to within its change of
  /// tilt, so the mean of the x and y rates over a drive of D seconds is their bias to within
  /// (change of roll or pitch) / D (docs/vislam.md). `Given`: `gyro_bias` as set.
  enum class GyroBias { None, Level, Given };
  GyroBias gyro_bias_mode = GyroBias::None;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< [rad/s]; with Level, filled by the run
  /// Localize mode: the known map, in the first camera's frame (what landmarks.csv holds).
  struct MapPoint {
    int id = -1;
    Eigen::Vector3d p_c0 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  };
  std::vector<MapPoint> map;
};

/// The map of a `slambot vislam --out` folder's landmarks.csv, for --mode localize. Throws
/// std::invalid_argument naming the file, line and column of a problem.
std::vector<VislamRunOptions::MapPoint> readVislamMap(const std::string& path);

/// The white noise of the dataset's velocities, estimated from the data alone: per axis, the
/// robust sd (1.4826 x median absolute deviation) of the first differences of the samples over
/// sqrt(2) is the per-sample sd sigma (the motion itself changes little between samples), and
/// sigma sqrt(tau), tau the mean frame interval, the density that VislamOptions::W takes:
/// W = diag(density^2). 0027.npz gives sigma = 0.51 m/s and 0.052 rad/s (the course added
/// noise to it), 03.npz 0.01-0.03 m/s and 0.011-0.017 rad/s.
struct VelocityNoise {
  Eigen::Vector3d linear_sigma = Eigen::Vector3d::Zero(), angular_sigma = Eigen::Vector3d::Zero();  ///< per sample
  Eigen::Vector3d linear_density = Eigen::Vector3d::Zero(), angular_density = Eigen::Vector3d::Zero();
  double tau = 0.0;  ///< mean frame interval [s]
  slam::Mat6 W() const;
};
VelocityNoise estimateVelocityNoise(const VislamDataset& data);

/// The body twist sample of frame k as the filter takes it: the file's velocities rotated into
/// the extrinsic's IMU frame (VislamRunOptions::imu_t_cam_velocities) and the angular velocity
/// less `gyro_bias` [rad/s].
struct BodyTwist {
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero(), w_b = Eigen::Vector3d::Zero();
};
BodyTwist bodyTwistOf(const VislamDataset& data, std::size_t k, VislamRunOptions::ImuTCamVelocities axes,
                      const Eigen::Vector3d& gyro_bias);

/// VislamRunOptions::GyroBias::Level over the first `frames` frames (all if < 0): the mean x and
/// y angular rates, with the axes applied, by the trapezoidal rule over time; z = 0.
Eigen::Vector3d levelGyroBias(const VislamDataset& data, VislamRunOptions::ImuTCamVelocities axes, int frames = -1);

/// One frame of a run.
struct VislamFrame {
  double t = 0.0;             ///< time since the first frame [s]
  slam::SE3 T_wi;             ///< the IMU pose (world = the IMU frame at frame 0)
  slam::Mat6 P_cam = slam::Mat6::Zero();  ///< camera pose covariance, NEES convention [dp ; dtheta]
  slam::SE3 T_wi_dr;          ///< dead reckoning's IMU pose
  slam::VislamFrameReport report;
  /// Reprojection residuals of this frame's observations of landmarks of the final map, at
  /// the frame's estimated pose and the final landmark estimate: RMS over the four pixel
  /// coordinates [px] and the number of observations (0: none).
  double residual_rms = 0.0;
  int residual_count = 0;
};

struct VislamRunResult {
  std::string mode;                       ///< slam::vislamModeName
  slam::StereoRig rig;
  double t0 = 0.0;                        ///< the first frame's time stamp as stored [s]
  std::vector<VislamFrame> frames;
  std::vector<slam::LandmarkEstimate> landmarks;  ///< the final map (world frame)
  slam::VislamRejections rejected;        ///< since the start
  bool diverged = false;
  int diverged_frame = -1;
  std::string divergence;
  slam::InnovationHealthReport health;
  double seconds = 0.0;                   ///< filter time [s]; not deterministic
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  ///< the bias subtracted [rad/s]
};

/// Run the filter in `options.filter.mode` and dead reckoning over the dataset. The world
/// frame is the IMU frame at the first frame (T_wi(0) = I, exact: the gauge). Throws
/// std::invalid_argument for options the filter refuses (their message) or for localize.
VislamRunResult runVislamDataset(const VislamDataset& data, const VislamRunOptions& options);

/// The camera pose in the first camera's frame (KITTI's convention: camera 0 at the identity):
/// T_c0c = (T_wi(0) T_ic)^-1 T_wi T_ic.
slam::SE3 cameraInFirstCamera(const VislamRunResult& r, const slam::SE3& T_wi);

/// Write the run into `dir` (complete or not at all; `overwrite` as for `slambot run --out`):
/// est_cam.tum and est_cam.kitti (the filter's camera in the first camera's frame, TUM times
/// since the first frame), dr_cam.tum and dr_cam.kitti (dead reckoning's), est_imu.tum (the
/// IMU pose), landmarks.csv (the map in the first camera's frame, with covariances),
/// metrics.csv (per frame: measured, fused, rejections, NIS, residuals, pose sd), summary.json,
/// timing.json.
void writeVislamDirectory(const VislamDataset& data, const VislamRunResult& r, const VislamRunOptions& options,
                          const std::string& dir, bool overwrite);

}  // namespace sim
