#pragma once
// sim::Scorer: an estimator's estimates against the truth, frame by frame, whatever the
// estimator: the camera's pose NEES (6, 3 and 3 dof), errors and NIS where it estimates the
// camera (a planar robot's pose: 3, 2 and 1 dof, its landmarks 2 dof); the NEES of its
// converged static map features (3 dof); its moving-feature trackers
// in the world frame (6 dof); the truth of each classification over the frames it was
// classified in; and the trace of one watched tracker for the observability tools. Truth
// comes only from a TruthSource. docs/consistency.md.

#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "sim/scoring/classification.hpp"
#include "sim/scoring/frame_metrics.hpp"
#include "sim/truth/truth_source.hpp"
#include "slam/estimator/estimator.hpp"

namespace sim {

/// One frame of one watched tracker (RunOptions::watch_feature), for the observability tools.
struct TrackerTrace {
  int frame = 0;
  double t = 0.0;
  bool tracked = false;   ///< a tracker of the feature exists after this frame
  bool measured = false;  ///< the feature was measured in this frame
  bool finite = false;    ///< its world estimate is finite (scored)
  slam::Vec7 x = slam::Vec7::Zero();   ///< robocentric state after the update
  slam::EgoMotion ego;                 ///< the ego-motion from the previous frame the trackers were given
  slam::Vec6 y = slam::Vec6::Zero();   ///< world estimate [p_w ; v_w]
  slam::Mat6 P = slam::Mat6::Zero();   ///< its covariance
  slam::Vec6 truth = slam::Vec6::Zero();  ///< true [p_w ; v_w]
  double nees = NAN;                   ///< 6 dof
};

/// One tracker after one frame, for trackers.csv (docs/output-formats.md): its world
/// estimate and covariance, the truth of its feature and the NEES the scorer gave it.
struct TrackerRecord {
  int frame = 0;
  double t = 0.0;
  int id = -1;             ///< feature id the tracker follows
  int object = -1;         ///< true moving object of the feature (-1: static or no truth)
  bool finite = false;     ///< the tracker has a world estimate (not at infinity)
  bool has_truth = false;  ///< the feature has a truth (`truth` is filled)
  slam::Vec6 y = slam::Vec6::Constant(NAN);      ///< [p_w ; v_w] [m, m/s]
  slam::Mat6 P = slam::Mat6::Constant(NAN);      ///< its covariance
  slam::Vec6 truth = slam::Vec6::Constant(NAN);  ///< true [p_w ; v_w]
  double nees = NAN;       ///< (truth - y)^T P^-1 (truth - y), 6 dof; NaN when not scored
};

/// A planar pose covariance whose smallest eigenvalue is at or below this fraction of its
/// largest is numerically singular and not scored (NEES NaN).
constexpr double kPlanarRankTolerance = 1e-10;

class Scorer {
 public:
  /// watch_feature: feature id whose tracker is traced (-1: none).
  Scorer(const TruthSource& truth, int watch_feature = -1);

  /// Score the estimator after a frame it processed; `input` is the camera frame it was
  /// given (the ids it observed). Fills m (frame and t are the caller's) and, when a feature
  /// is watched, trace's tracker fields. Returns the camera estimate it scored (empty for an
  /// estimator without one).
  std::optional<slam::CameraEstimate> scoreFrame(const slam::Estimator& estimator, const slam::Frame& input, int frame, FrameMetrics* m,
                  TrackerTrace* trace);
  /// From now on, append one TrackerRecord per tracker and scored frame to *sink (null: stop).
  void recordTrackers(std::vector<TrackerRecord>* sink) { records_ = sink; }
  /// The watched feature's measurement flag and truth where the tracker gave none.
  void finishTrace(const slam::Frame& measurements, TrackerTrace* trace) const;

  /// Every classification record of the estimator with its truth: moving if the feature
  /// moved at any frame it was observed in while being classified (its top speed over the
  /// window); a record never observed after a re-test gets the truth now.
  std::vector<ClassifiedFeature> classifications(const slam::Estimator& estimator) const;

 private:
  void scoreCamera(const slam::Estimator& estimator, const slam::CameraEstimate& c,
                   const slam::EstimatorFrameReport& rep, FrameMetrics* m) const;
  void scorePlanar(const slam::Estimator& estimator, const slam::PlanarPoseEstimate& p,
                   const slam::EstimatorFrameReport& rep, FrameMetrics* m) const;
  void scoreTrackers(const slam::Estimator& estimator, const slam::EstimatorFrameReport& rep, FrameMetrics* m,
                     TrackerTrace* trace) const;
  const TruthSource& truth_;
  int watch_;
  std::vector<TrackerRecord>* records_ = nullptr;
  std::map<std::pair<int, int>, ClassifiedFeature> window_truth_;  // (id, attempt) -> truth so far
};

}  // namespace sim
