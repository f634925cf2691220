#pragma once
// MonoSLAMBOT: MonoSLAM for the static world, a bearing-only tracker for each moving feature,
// and the classifier between them. Every new feature is a candidate until the classifier
// decides; static ones may enter the map, moving ones get a tracker that rides on the SLAM
// camera, undecided ones keep collecting rays up to a limit. A map feature whose innovations
// turn persistently inconsistent is suspended and classified again (an object that starts to
// move): static, it is fused again; moving, it leaves the map. docs/classification.md,
// section "MonoSLAMBOT".

#include <functional>
#include <map>
#include <optional>
#include <set>

#include "slam/bot/tracker_bank.hpp"
#include "slam/classify/feature_classifier.hpp"
#include "slam/core/frame.hpp"
#include "slam/monoslam/monoslam.hpp"

namespace slam {

struct MonoSlamBotOptions {
  MonoSlamOptions slam;            ///< the map's filter (consistency_window drives the re-tests)
  ClassifierOptions classifier;
  TrackerBankOptions trackers;
  /// Take map features the consistency watch flags out of the map and classify them again.
  bool retest_inconsistent = true;
  /// While a flagged map feature is classified again it stays in the map suspended
  /// (MonoSlam::suspend: kept in the state, not fused), so that a static verdict restores it
  /// with its estimate and correlations; a moving verdict removes it. false: it leaves the
  /// map at once and a static verdict initialises it again from one pixel.
  bool suspend_retested = true;
  /// Frames a feature may stay suspended: a re-test still pending after them (the feature
  /// left the view, typically) ends with the feature's removal from the map, as without
  /// suspension. Typical: the classifier's max_frames (90).
  int max_suspended_frames = 90;
  /// A re-test that ends undecided (given up after max_frames) returns the feature to the
  /// map: it was mapped, and the re-test found no motion. With suspend_retested it is
  /// resumed, otherwise initialised again when MonoSLAM has room. false: it is dropped.
  bool restore_undecided_retests = false;
  /// A feature decided static enters the map when MonoSLAM has room for it (a free grid
  /// cell), which may be long after the rays it was decided on. One still outside the map
  /// this many frames after its decision is classified again first (cause "stale"): the
  /// object may have started to move. 0: a static decision never lapses. Typical 240 (8 s
  /// at 30 Hz; shorter lapses thin the map: docs/results.md).
  int static_decision_frames = 240;
  /// Correlated rays: the classifier's rays come from keyframes whose poses are cloned into
  /// the map filter (MonoSlam::addPoseClone), so that the test has the joint covariance of
  /// the poses (errors of nearby SLAM poses are nearly equal). false: each ray with its own
  /// pose covariance as if independent (conservative; docs/classification.md measures both).
  bool correlated_rays = true;
  double keyframe_baseline = 0.05;  ///< camera travel between keyframes [m] (map units)
  int max_keyframes = 16;           ///< pose clones kept; the oldest goes first
  /// Where the trackers' ego-motion covariance comes from on the SLAM camera. `PoseClones`:
  /// while trackers exist, the pose of each frame is cloned into the map filter, and the
  /// ego-motion from the previous frame's clone (refined by this frame's update) to the
  /// current pose gets the covariance of the joint error of the two poses
  /// (egoMotionBetween's Jacobians). `Rates`: the first version, from the velocity
  /// covariance of the previous frame alone (egoMotionFromEstimates), which left out the
  /// pose corrections of the update and understated the error (docs/bot.md, section 14.1).
  enum class EgoMotionCovariance { PoseClones, Rates };
  EgoMotionCovariance ego_motion_covariance = EgoMotionCovariance::PoseClones;
};


struct MonoSlamBotReport {
  int candidates = 0;          ///< features still being classified after the frame
  int decided_static = 0;      ///< classifications that ended static in this frame
  int decided_moving = 0;      ///< ... moving
  int given_up = 0;            ///< ... undecided (given up; re-opened later if ClassifierOptions says so)
  int reopened = 0;            ///< given-up candidates classified again in this frame (ClassifierOptions::reopen_*)
  int retested = 0;            ///< map features suspended (or taken out of the map) for a new classification
  int to_trackers = 0;         ///< map features handed to a tracker (oracle: truth says moving now)
  bool keyframe = false;       ///< a keyframe (pose clone) was taken in this frame
};

/// The ego-motion between two SLAM estimates a (earlier) and b: the relative motion of the
/// estimated poses, with the covariance of the motion over dt from a's velocity covariance,
/// [dT ; dtheta] = [-R_cw(a) dt dv ; -dt domega] (docs/bot.md, "Ego-motion from SLAM").
EgoMotion egoMotionFromEstimates(const CameraEstimate& a, const CameraEstimate& b);

class MonoSlamBot {
 public:
  /// Labels from outside (the simulator's truth: the `oracle` estimator): moving(id) at the
  /// current frame. With them the classifier is not used.
  using Labels = std::function<bool(int id)>;

  MonoSlamBot(const Pinhole& cam, const MonoSlamBotOptions& options, const MonoSlam::InitialCamera& init);

  void setOracle(Labels moving) { oracle_ = std::move(moving); }
  void addKnownLandmark(int id, const Eigen::Vector3d& p_w, const Eigen::Matrix3d& P) {
    slam_.addKnownLandmark(id, p_w, P);
  }

  /// Active search (image mode): propagate the map filter to time t and return where its
  /// visible features should appear, with innovation covariances for measurements of sd
  /// pixel_sigma [px] (MonoSlam::predictMeasurements). process() of the frame at t follows.
  std::vector<MeasurementPrediction> predict(double t, double pixel_sigma) {
    slam_.predict(t);
    return slam_.predictMeasurements(pixel_sigma);
  }
  /// Propagate the map filter to time t (no measurement).
  void advance(double t) { slam_.predict(t); }
  /// True if measurements of feature id are of no further use: deleted from the map for
  /// failed matches (and not to be started again), its tracker deleted, or its classification
  /// given up undecided with no re-opening (ClassifierOptions::reopen_*). An image front end
  /// may stop tracking it.
  bool discarded(int id) const;

  /// One frame: predict the map filter to frame.t, route every measurement (map, tracker or
  /// classifier), update. known_T_wc: classify and track on this pose with zero covariance
  /// instead of the SLAM estimate (the `known_camera` mode of the experiments).
  void process(const Frame& frame, const SE3* known_T_wc = nullptr);

  const MonoSlam& slam() const { return slam_; }
  const TrackerBank& trackers() const { return bank_; }
  TrackerBank& trackers() { return bank_; }
  const FeatureClassifier& classifier() const { return classifier_; }
  const MonoSlamBotReport& report() const { return report_; }
  bool diverged() const { return slam_.diverged(); }
  /// The pose the trackers rode on in the last frame, with its covariance (zero if known).
  const SE3& trackerPose() const { return pose_; }
  const Mat6& trackerPoseCovariance() const { return pose_cov_; }
  /// The ego-motion given to the trackers in the last frame (identity at the first).
  const EgoMotion& lastEgoMotion() const { return ego_; }

 private:
  void enableCorrelatedRays();
  Pinhole cam_;
  MonoSlamBotOptions options_;
  MonoSlam slam_;
  FeatureClassifier classifier_;
  TrackerBank bank_;
  Labels oracle_;
  MonoSlamBotReport report_;
  std::optional<CameraEstimate> last_;  // the trackers' camera at the previous frame
  int ego_clone_ = -1;  // pose clone of the previous frame for the ego-motion (PoseClones), or -1
  SE3 pose_;
  Mat6 pose_cov_ = Mat6::Zero();
  EgoMotion ego_;
  Frame slam_in_, moving_in_;
  std::vector<int> keyframes_;  // pose-clone handles, oldest first
  Vec3 last_keyframe_position_ = Vec3::Zero();
  std::vector<const FeatureMeasurement*> candidates_;
  std::vector<const FeatureMeasurement*> given_up_;  // measurements of given-up candidates (re-open rule)
  std::map<int, int> suspended_since_;  // suspended map features: frame of the suspension
  std::set<int> restored_;  // re-tests given up undecided, allowed back into the map (no suspension)
};

}  // namespace slam
