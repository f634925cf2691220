#pragma once
// The set of bearing-only trackers of a run: one per moving feature id, created at its first
// measurement, predicted through every ego-motion, updated by the measurements of its id,
// deleted after repeated misses, capped in number. Who decides which features are moving is
// the caller's business (truth labels now, the classifier later).

#include <functional>
#include <map>
#include <vector>

#include "slam/bot/bearing_only_tracker.hpp"
#include "slam/core/frame.hpp"

namespace slam {

struct TrackerBankOptions {
  BotOptions bot;
  int max_trackers = 100;        ///< cap; new features beyond it are not tracked
  int delete_after_misses = 15;  ///< consecutive frames without an accepted measurement before deletion
};

/// A tracker's estimate in the world frame for scoring.
struct TrackerEstimate {
  int id = -1;                 ///< feature id
  int age = 0;                 ///< frames since creation (0 at the creating frame)
  int first_frame = 0;         ///< frame of creation
  bool finite = false;         ///< false when the point is at infinity (no world estimate)
  Vec6 y = Vec6::Zero();       ///< [p_w ; v_w]
  Mat6 P = Mat6::Zero();       ///< its covariance (tracker part plus, if given, the camera pose's)
  Vec7 x = Vec7::Zero();       ///< robocentric state
};

struct TrackerBankReport {
  int trackers = 0;   ///< after the frame
  int created = 0, deleted = 0, updated = 0, gated = 0, behind = 0;
  double nis_sum = 0.0;  ///< sum of the fused measurements' chi-square (2 dof each; `updated` of them)
};

class TrackerBank {
 public:
  TrackerBank(const Pinhole& cam, const TrackerBankOptions& options);

  /// Move every tracker through the ego-motion from the previous frame to this one.
  void predict(const EgoMotion& m);
  /// Update the trackers with the measurements of `moving` (the moving features of this
  /// frame), create trackers for ids not seen before (up to the cap; deleted ids are not
  /// tracked again), delete those that missed delete_after_misses frames in a row.
  void update(const Frame& moving);
  /// The same, with the pose T_wc of the camera the trackers ride on at this frame, which a
  /// prior provider (setPriorMeans) needs.
  void update(const Frame& moving, const SE3& T_wc);

  /// Where new trackers take the means of their prior from: provider(id, T_wc, &w, &v)
  /// returns true and sets w and v (camera frame) for feature id, or false for the defaults
  /// (BotOptions::inverse_depth_mean, v = 0). The simulator's `truth_sampled` initialisation
  /// draws them around the truth; the sd stay those of BotOptions.
  using PriorMeans = std::function<bool(int id, const SE3& T_wc, double* w, Eigen::Vector3d* v)>;
  void setPriorMeans(PriorMeans provider) { prior_means_ = std::move(provider); }

  /// World-frame estimates given the camera pose T_wc (and, if not null, its 6x6 covariance
  /// in the pose perturbation, added through J_y_pose: the tracker and the camera estimate
  /// are treated as uncorrelated).
  std::vector<TrackerEstimate> estimates(const SE3& T_wc, const Mat6* P_pose = nullptr) const;

  const TrackerBankReport& report() const { return report_; }
  int size() const { return static_cast<int>(trackers_.size()); }
  /// The tracker of a feature id, or nullptr.
  const BearingOnlyTracker* tracker(int id) const;
  /// True if feature id had a tracker that was deleted (it is never tracked again).
  bool retired(int id) const;

 private:
  struct Entry {
    BearingOnlyTracker tracker;
    int first_frame = 0;
    int age = 0;
    int misses = 0;
  };
  Pinhole cam_;
  TrackerBankOptions options_;
  std::map<int, Entry> trackers_;
  std::vector<int> retired_;  // sorted ids never to be tracked again
  TrackerBankReport report_;
  PriorMeans prior_means_;
  SE3 pose_;  // of the current update, for prior_means_
};

}  // namespace slam
