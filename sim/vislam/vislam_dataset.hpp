// The KITTI-based visual-inertial course data (docs/vislam.md, "Data: the .npz files"): per
// frame a time stamp, the body's linear and angular velocity and the stereo feature tracks,
// with the camera intrinsics, the stereo baseline and the camera-IMU extrinsic. Read from the
// .npz archives of /work/shared/external/vislam and checked; errors are NpzError.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sim/io/npz.hpp"
#include "slam/estimator/sensor_event.hpp"
#include "slam/geometry/se3.hpp"

namespace sim {

/// Which of the two key sets a file uses: the extrinsic and the angular velocity went by
/// other names in different years of the course.
enum class VislamKeys {
  ImuTCam,  ///< `imu_T_cam` and `angular_velocity` (03.npz, KITTI-360)
  CamTImu,  ///< `cam_T_imu` and `rotational_velocity` (0027.npz, KITTI raw)
};

/// "imu_T_cam/angular_velocity" or "cam_T_imu/rotational_velocity".
const char* vislamKeysName(VislamKeys k);

/// Counts over the features, for a report and for the estimator's gating.
struct VislamSummary {
  std::size_t observations = 0;          ///< observed (frame, feature) pairs
  int min_observed = 0;                  ///< fewest observed features in a frame
  int max_observed = 0;                  ///< most observed features in a frame
  std::size_t nonpositive_disparity = 0; ///< observations with uL - uR <= 0 (kept)
};

struct VislamDataset {
  std::string path;
  VislamKeys keys = VislamKeys::ImuTCam;
  std::vector<double> t;                 ///< per frame [s] as stored (Unix time), strictly increasing
  double fx = 0, fy = 0, cx = 0, cy = 0; ///< left-camera pinhole intrinsics [px]
  double baseline = 0;                   ///< stereo baseline b > 0 [m]
  /// Camera to IMU: the pose of the (left) camera in the IMU frame, p_imu = R p_cam + t.
  slam::SE3 T_imu_cam;
  std::vector<Eigen::Vector3d> v_b;      ///< per frame, body (IMU) linear velocity [m/s]
  std::vector<Eigen::Vector3d> w_b;      ///< per frame, body (IMU) angular velocity [rad/s]
  /// Per frame, the observed features: id = the feature's column in the file, z = [uL vL uR vR]
  /// [px], sigma = 1 (a placeholder; the estimator sets its own noise).
  std::vector<std::vector<slam::StereoFeature>> frames;
  int num_features = 0;                  ///< M, columns of `features`
  VislamSummary summary;

  std::size_t size() const { return t.size(); }
};

/// Reads and checks a course .npz: keys and shapes (features 4xMxT, time_stamps 1xT,
/// velocities 3xT, K 3x3 pinhole, b scalar > 0, the extrinsic a rigid 4x4 with a rotation
/// orthonormal to 1e-6), strictly increasing times, finite values. A feature column is
/// unobserved in a frame when all four of its entries are -1; some but not all -1 is an error.
/// Memory: the features are read once as doubles (M*T*32 bytes) and then freed.
VislamDataset loadVislamNpz(const std::string& path, NpzLimits limits = {});

/// The same from an archive in memory (`name` stands for the file in messages).
VislamDataset loadVislamNpzBytes(std::string bytes, const std::string& name, NpzLimits limits = {});

}  // namespace sim
