#pragma once
// slam::Estimator: the one interface through which a run loop drives any estimator. It is
// handed sensor events in time order and asked for its estimates, each with its covariance
// in the NEES convention of docs/geometry.md (pose error [p_true - p_est ; Log(R_est^T R_true)]):
// camera pose and rates where it has them, map features, moving-feature trackers, the
// classification of features, what its last frame did, and its own health. The run loop
// never knows which estimator it holds (docs/architecture.md); an estimator that does not use
// a sensor kind ignores its events.

#include <optional>
#include <string>
#include <vector>

#include "slam/bot/tracker_bank.hpp"
#include "slam/classify/feature_classifier.hpp"
#include "slam/ekf/innovation_health.hpp"
#include "slam/estimator/sensor_event.hpp"
#include "slam/monoslam/monoslam.hpp"

namespace slam {

/// What an estimator does with a feature id now (for overlays and front ends).
enum class FeatureRole {
  Unknown,      ///< not in any of its filters
  KnownTarget,  ///< a point of known position (the known target)
  Mapped,       ///< a static map feature
  Tracked,      ///< followed by a moving-feature tracker
  Classifying,  ///< being classified static or moving
};

/// What the last processed frame did (zero where a part does not apply).
struct EstimatorFrameReport {
  // The map filter (FrameReport of MonoSLAM).
  int predicted_visible = 0, measured = 0, matched = 0, gated = 0;
  int landmarks = 0, added = 0, deleted = 0, switched = 0;
  double nis = 0.0;  ///< joint NIS of the fused measurements
  int nis_dof = 0;   ///< its degrees of freedom (0: nothing fused)
  FeatureInitCounts init;  ///< the map filter's feature initialisation, cumulative (valid: it counts)
  // Moving-feature trackers (TrackerBankReport).
  int trackers = 0, tracker_created = 0, tracker_deleted = 0, tracker_updated = 0, tracker_gated = 0;
  // Classification (MonoSlamBotReport).
  int candidates = 0, decided_static = 0, decided_moving = 0, given_up = 0;
  int retested = 0;  ///< map features taken out of the map for a re-test or handed to a tracker
};

/// The map filter's part of a frame report (counts and NIS of MonoSLAM's FrameReport).
void addMapReport(const FrameReport& map, EstimatorFrameReport* out);
/// The trackers' part (TrackerBankReport).
void addTrackerReport(const TrackerBankReport& trackers, EstimatorFrameReport* out);

/// An estimator's own state of health, judged without the truth. A numerical failure
/// (diverged) ends its estimates: a reported outcome of the run, never an abort. A failed
/// windowed innovation test (inconsistent: the innovations are larger than the filter's
/// covariance allows, or the gate rejects most of them; slam/ekf/innovation_health.hpp) is
/// reported too, and the estimator goes on. docs/consistency.md sec. 5.
struct EstimatorHealth {
  bool diverged = false;
  std::string reason;  ///< the filter's words
  InnovationHealthReport innovation;  ///< the windowed innovation tests; enabled false where the estimator has none
};

/// A planar robot's pose [x, y, heading] in the world frame with its covariance, in the NEES
/// convention of the plane: error [p_true - p_est ; wrap(phi_true - phi_est)] (docs/planar-slam.md).
struct PlanarPoseEstimate {
  double t = 0.0;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();  ///< [m, m, rad]
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
};

/// A planar point landmark [x, y] in the world frame with its covariance.
struct PlanarLandmarkEstimate {
  int id = -1;  ///< the id of its range-bearing returns
  Eigen::Vector2d p = Eigen::Vector2d::Zero();  ///< [m]
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();  ///< [m^2]
};

class Estimator {
 public:
  virtual ~Estimator() = default;

  /// What runs, as summaries name it ("monoslam", "monoslambot", "oracle", "bot", ...).
  virtual std::string name() const = 0;

  /// Propagate to time t without a measurement (t not before the last event's time).
  virtual void advance(double t) = 0;
  /// Take one event. Returns false if the estimator does not use events of its kind (then
  /// nothing changed).
  virtual bool process(const SensorEvent& event) = 0;

  /// Active search: propagate to t and return where the estimator expects its features in a
  /// camera image at t, with the innovation covariance of a measurement of sd pixel_sigma
  /// [px]. Default: advance(t), no predictions.
  virtual std::vector<MeasurementPrediction> predictMeasurements(double t, double pixel_sigma);
  /// True if measurements of feature id are of no further use to the estimator (a front end
  /// may stop tracking it).
  virtual bool discarded(int id) const;
  virtual FeatureRole role(int id) const;

  /// The camera (or body) estimate now; empty for an estimator that does not estimate it.
  virtual std::optional<CameraEstimate> camera() const;
  /// Map features as Euclidean points where they can be (LandmarkEstimate::euclidean).
  virtual std::vector<LandmarkEstimate> landmarks() const;
  /// A planar robot's pose (3 dof); empty for an estimator of a camera in 3D. The scorer
  /// scores this in place of camera() when it is given.
  virtual std::optional<PlanarPoseEstimate> planarPose() const;
  /// A planar robot's map of point landmarks.
  virtual std::vector<PlanarLandmarkEstimate> planarLandmarks() const;
  /// True if the estimator tracks moving features (trackers() may then be non-empty).
  virtual bool tracksMovingFeatures() const;
  /// Moving-feature trackers in the world frame, with the uncertainty of the camera they ride
  /// on included where it is estimated.
  virtual std::vector<TrackerEstimate> trackers() const;
  /// The trackers' last ego-motion (identity before the second frame); null without trackers.
  virtual const EgoMotion* lastEgoMotion() const;
  /// True if the estimator classifies features static or moving.
  virtual bool classifies() const;
  /// The classification record of feature id (its latest attempt), or null.
  virtual const ClassificationRecord* classification(int id) const;
  /// Every classification record so far, in the order they were started.
  virtual std::vector<ClassificationRecord> classifications() const;

  /// What the last processed camera frame did.
  virtual EstimatorFrameReport frameReport() const;
  virtual EstimatorHealth health() const = 0;

  /// Seconds spent in advance/process/predictMeasurements so far (wall clock; not deterministic).
  double seconds() const { return seconds_; }

 protected:
  double seconds_ = 0.0;
};

/// Adds the wall-clock time of its scope to a seconds counter.
class ScopedTimer {
 public:
  explicit ScopedTimer(double* seconds);
  ~ScopedTimer();
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double* seconds_;
  long long start_ns_;
};

}  // namespace slam
