#pragma once
// EKF-SLAM of a planar robot with range-bearing observations of point landmarks (known data
// association), one state layout [x, y, phi, l1x, l1y, ...] and one update routine (the
// block EKF core of slam/ekf), with the linearisation point chosen by a policy: at the latest
// estimates (the standard EKF), at the truth (the "ideal" reference), at the first estimates
// (FEJ, Huang, Mourikis and Roumeliotis, IJRR 2010, section 5) or projected onto the
// observability constraint (OC). The rules and their equations: docs/planar-slam.md, section 3.

#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <vector>

#include "slam/ekf/ekf_state.hpp"
#include "slam/ekf/ekf_update.hpp"
#include "slam/planar/planar_motion.hpp"

namespace slam {

/// Where the filter evaluates its Jacobians. The estimate itself is always propagated and
/// predicted with the models at the current estimate; only the Jacobians differ.
enum class Linearisation {
  /// Latest estimates: Phi_k at x_{k|k}, H_k at x_{k|k-1} (estimator type `ekf_slam`).
  Standard,
  /// The true states, given by the caller (`ideal_ekf`): the consistency reference.
  Ideal,
  /// First estimates (`fej_ekf`): Phi_k = [[I, J (p_{k+1|k} - p_{k|k-1})], [0, 1]],
  /// H_k at the propagated robot pose and each landmark's first estimate.
  FirstEstimates,
  /// Observability-constrained (`oc_ekf`): Phi_k as FEJ (the unique Phi of that form that maps
  /// the unobservable subspace N_k onto N_{k+1}); H_k at the latest estimates, then projected
  /// to the closest (Frobenius) H* with H* N_k = 0.
  ObservabilityConstrained,
};

/// The estimator type name of a linearisation ("ekf_slam", "ideal_ekf", "fej_ekf", "oc_ekf").
const char* linearisationName(Linearisation l);

struct PlanarEkfOptions {
  Linearisation linearisation = Linearisation::Standard;
  /// Initial robot pose estimate [m, m, rad]; typical: the true start (it defines the frame).
  Vec3 initial_pose = Vec3::Zero();
  /// Its covariance [m^2, m^2, rad^2]; zero (the pose that defines the world frame) is allowed.
  Mat3 initial_covariance = Mat3::Zero();
  /// Range noise standard deviation [m]; Huang's configuration 0.1 m. > 0.
  double sigma_range = 0.1;
  /// Bearing noise standard deviation [rad]; > 0.
  double sigma_bearing = 0.1;
};

/// The true states an Ideal filter linearises at (the other policies ignore them).
struct PlanarTruth {
  Vec3 robot = Vec3::Zero();                       ///< true pose at the time of the call
  const std::vector<Vec2>* landmarks = nullptr;    ///< true landmark positions, indexed by id
};

struct RangeBearingObservation {
  int landmark = -1;         ///< landmark id (known data association), >= 0
  Vec2 z = Vec2::Zero();     ///< [range m, bearing rad]
};

/// The Jacobians one update used, for the observability analysis (planar_observability.hpp).
struct PlanarMeasurementJacobian {
  int landmark = -1;
  Mat23 H_R = Mat23::Zero();  ///< d h / d x_R as used (projected for OC)
  Mat2 H_L = Mat2::Zero();    ///< d h / d p_L as used
};

class PlanarEkfSlam {
 public:
  /// Throws std::invalid_argument on bad options, and when an Ideal filter gets no truth.
  explicit PlanarEkfSlam(const PlanarEkfOptions& options, const PlanarTruth* truth = nullptr);

  /// Propagate with the measured robot-frame increment d (odometryMotion) of covariance Q_d
  /// [m^2, m^2, rad^2] (rank 2 when it comes from velocity noise). truth: the true pose after
  /// the motion (Ideal only).
  void propagate(const Vec3& d, const Mat3& Q_d, const PlanarTruth* truth = nullptr);

  /// Landmarks seen for the first time are initialised from their measurement at the
  /// propagated pose (landmarkFromRangeBearing, cross-covariances through its Jacobians); the
  /// others are fused in one batch by ekfUpdate. truth: the true states now (Ideal only).
  UpdateReport observe(const std::vector<RangeBearingObservation>& z, const PlanarTruth* truth = nullptr);

  /// What an association gate needs (slam/planar/data_association.hpp): for every landmark in
  /// the state, in landmarkIds() order, the predicted measurement from the current estimate
  /// and the joint covariance C = H P H^T of all of them (2L x 2L; H at the current estimate,
  /// whatever the linearisation policy: association compares with the estimate).
  void predictAll(std::vector<Vec2>* z_hat, Eigen::MatrixXd* C) const;
  /// The measurement noise covariance diag(sigma_range^2, sigma_bearing^2).
  Mat2 measurementNoise() const;

  /// Remove a landmark from the state (its rows and columns: marginalised out). False for an
  /// unknown id. Used for tentative landmarks that were never confirmed (clutter).
  bool removeLandmark(int id);

  Linearisation linearisation() const { return options_.linearisation; }
  Vec3 pose() const;
  Mat3 poseCovariance() const;
  bool hasLandmark(int id) const;
  Vec2 landmark(int id) const;
  Mat2 landmarkCovariance(int id) const;
  /// Ids of the landmarks in the state, in the order of their columns.
  const std::vector<int>& landmarkIds() const { return landmark_order_; }
  const EkfState& state() const { return state_; }

  /// The robot block of the last propagation's Jacobian Phi_k (the landmarks' is I).
  const Mat3& lastPropagationJacobian() const { return last_Phi_; }
  /// The Jacobians of the last observe() call's update (not of the initialisations).
  const std::vector<PlanarMeasurementJacobian>& lastMeasurementJacobians() const { return last_H_; }

 private:
  struct LandmarkSlot {
    BlockId block = -1;
    Vec2 first_estimate = Vec2::Zero();
  };
  const Vec2& trueLandmark(const PlanarTruth* truth, int id) const;

  PlanarEkfOptions options_;
  EkfState state_;
  BlockId robot_ = -1;
  std::unordered_map<int, LandmarkSlot> landmarks_;
  std::vector<int> landmark_order_;
  Vec3 propagated_pose_ = Vec3::Zero();  // x_{k|k-1}: the FEJ / OC robot linearisation point
  Vec3 true_pose_ = Vec3::Zero();        // the truth at the last call (Ideal)
  Mat3 last_Phi_ = Mat3::Identity();
  std::vector<PlanarMeasurementJacobian> last_H_;
};

}  // namespace slam
