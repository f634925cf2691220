// Trajectories of other systems and of slambot's truth, read from the two plain-text formats
// that evaluation tools share (TUM and KITTI), for scoring with APE/RPE (docs/eval.md).
// Readers never print: a failure comes back with the file, the line and what was expected.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slam/geometry/se3.hpp"

namespace sim::eval {

/// A sequence of poses T_wc (camera to world), with timestamps when the format has them.
struct Trajectory {
  std::vector<double> t;           ///< timestamps [s]; empty for KITTI files
  std::vector<slam::SE3> poses;    ///< T_wc per row of the file, in file order

  std::size_t size() const { return poses.size(); }
  bool hasTimestamps() const { return !t.empty(); }
};

/// Where and why reading a trajectory failed.
struct ReadError {
  std::string file;     ///< path as given
  int line = 0;         ///< 1-based line number; 0 when the file as a whole is at fault
  std::string message;  ///< what was expected and what was found

  /// "file:line: message" (or "file: message" when line is 0).
  std::string str() const;
};

/// TUM format: per line `t tx ty tz qx qy qz qw` separated by spaces or tabs; lines that are
/// empty or start with '#' are skipped. The quaternion (Hamilton, scalar last in the file) is
/// normalised; a zero quaternion is an error. Returns false and fills `err` on bad input.
bool readTum(const std::string& path, Trajectory* out, ReadError* err);

/// KITTI format: per line the 12 numbers of the 3x4 matrix [R | t] row-major; no timestamps,
/// poses are associated by index. R is taken as written (no re-orthonormalisation, like evo).
bool readKitti(const std::string& path, Trajectory* out, ReadError* err);

/// KITTI with timestamps (`kitti_t`): per line the time [s], then the 12 numbers of [R | t]
/// row-major (13 columns; the layout of the KITTI odometry poses with their times.txt pasted
/// in front, e.g. shared/external/vislam/kitti07_poses.txt). Associated by timestamp, as TUM.
bool readKittiTimed(const std::string& path, Trajectory* out, ReadError* err);

/// One KITTI line: the 12 numbers of [R | t] row-major, 17 significant digits, "\n".
std::string kittiLine(const slam::SE3& T);

/// One TUM line "t tx ty tz qx qy qz qw\n" (time with 9 decimals, the rest with 17
/// significant digits, so readTum gives the pose back exactly).
std::string tumLine(double t, const slam::SE3& T);

/// One line of OpenVINS's ov_eval trajectory format (its Loader reads 20 space-separated
/// numbers): `t tx ty tz qx qy qz qw`, as tumLine, then the upper triangle of the 3x3
/// orientation covariance (Pr11 Pr12 Pr13 Pr22 Pr23 Pr33) and of the 3x3 position covariance
/// (Pt11 ... Pt33). `P_pose` is in slambot's NEES convention [dp ; dtheta] with
/// R_true = R_est Exp(dtheta), which is ov_eval's: its orientation error is the body-frame
/// Log(R_est^T R_true) up to sign, its position error world-frame. The position-orientation
/// cross-covariance has no place in the format and is dropped.
std::string ovEvalLine(double t, const slam::SE3& T, const Eigen::Matrix<double, 6, 6>& P_pose);

}  // namespace sim::eval
