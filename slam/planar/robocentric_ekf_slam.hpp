#pragma once
// Robocentric EKF-SLAM (Castellanos, Martinez-Cantin, Tardos and Neira, "Robocentric map
// joining: improving the consistency of EKF-SLAM", RAS 55(1), 2007), planar, range-bearing:
// the state is expressed in the CURRENT robot frame, x = [x_W^R (the world frame's pose seen
// from the robot), ^R p_L1, ^R p_L2, ...]. Each motion d re-expresses every element in the new
// robot frame (e <- ((-) d) (+) e, pose_composition.hpp), so the odometry noise enters every
// row; observations touch only their landmark. Estimator type `robocentric_ekf`. Known data
// association; Jacobians at the current estimates.

#include <unordered_map>
#include <vector>

#include "slam/ekf/ekf_state.hpp"
#include "slam/ekf/ekf_update.hpp"
#include "slam/planar/planar_ekf_slam.hpp"

namespace slam {

class RobocentricEkfSlam {
 public:
  /// options.linearisation is ignored (always the current estimates); the truth is unused.
  explicit RobocentricEkfSlam(const PlanarEkfOptions& options, const PlanarTruth* truth = nullptr);

  /// The robot moves by the measured increment d (covariance Q_d): every element e becomes
  /// ((-) d) (+) e, P <- F P F^T + G Q_d G^T with F block diagonal and G = d e' / d d stacked.
  void propagate(const Vec3& d, const Mat3& Q_d, const PlanarTruth* truth = nullptr);
  /// New landmarks from their measurement (independent of the rest of the state), the others
  /// fused in one batch; h(^R p) = rangeBearing(0, ^R p).
  UpdateReport observe(const std::vector<RangeBearingObservation>& z, const PlanarTruth* truth = nullptr);

  /// The robot pose in the world, (-) x_W^R, and its covariance J P_WW J^T.
  Vec3 pose() const;
  Mat3 poseCovariance() const;
  bool hasLandmark(int id) const { return landmarks_.count(id) > 0; }
  /// A landmark in the world frame, x_R^W (+) ^R p, and its covariance (first order, from
  /// the joint covariance of x_W^R and ^R p).
  Vec2 landmark(int id) const;
  Mat2 landmarkCovariance(int id) const;
  const std::vector<int>& landmarkIds() const { return landmark_order_; }
  const EkfState& state() const { return state_; }

  /// The Jacobians of the last propagation, for the observability analysis
  /// (planar_observability.hpp): the transition of x_W^R (3 x 3, at its estimate) and that of
  /// every landmark, the same for all (the rotation by -d_theta, independent of the estimate).
  const Mat3& lastWorldTransition() const { return last_F_W_; }
  const Mat2& lastLandmarkTransition() const { return last_F_L_; }
  /// The last update's Jacobians: H_L at each fused landmark's estimate; H_R (here d h / d x_W^R)
  /// is zero, since a robocentric observation does not involve the world frame.
  const std::vector<PlanarMeasurementJacobian>& lastMeasurementJacobians() const { return last_H_; }

 private:
  PlanarEkfOptions options_;
  EkfState state_;
  BlockId world_ = -1;
  std::unordered_map<int, BlockId> landmarks_;
  std::vector<int> landmark_order_;
  Mat3 last_F_W_ = Mat3::Identity();
  Mat2 last_F_L_ = Mat2::Identity();
  std::vector<PlanarMeasurementJacobian> last_H_;
};

}  // namespace slam
