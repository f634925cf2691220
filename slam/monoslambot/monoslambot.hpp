#pragma once
// MonoSLAMBOT: MonoSLAM for the static world, a bearing-only tracker for each moving feature,
// and the classifier between them. Every new feature is a candidate until the classifier
// decides; static ones may enter the map, moving ones get a tracker that rides on the SLAM
// camera, undecided ones keep collecting rays up to a limit. A map feature whose innovations
// turn persistently inconsistent is taken out of the map and classified again (an object that
// starts to move). docs/classification.md, section "MonoSLAMBOT".

#include <functional>
#include <optional>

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
  /// Correlated rays: the classifier's rays come from keyframes whose poses are cloned into
  /// the map filter (MonoSlam::addPoseClone), so that the test has the joint covariance of
  /// the poses (errors of nearby SLAM poses are nearly equal). false: each ray with its own
  /// pose covariance as if independent (conservative; docs/classification.md measures both).
  bool correlated_rays = true;
  double keyframe_baseline = 0.05;  ///< camera travel between keyframes [m] (map units)
  int max_keyframes = 16;           ///< pose clones kept; the oldest goes first
  /// Correlated mode: a feature classified static enters the map at once as an XYZ point
  /// triangulated from its rays, correlated with the state through the keyframes' clones
  /// (delayed initialisation), instead of waiting for MonoSLAM's undelayed initialisation
  /// from one pixel. Off by default: in room_walkers (20 runs) it made the camera ANEES worse
  /// (338 against 16), the XYZ form of a point seen over a few degrees of parallax being far
  /// from Gaussian. docs/classification.md, "Mapping the static features".
  bool map_triangulated = false;
};

/// The least-squares point of the viewing rays of pixels uvs from the camera states
/// [r ; q] (7 each, q not necessarily unit): min sum_i |(I - u_i u_i^T)(p - r_i)|^2, u_i the
/// unit ray directions. J_p_states (3 x 7 each) and J_p_uv (3 x 2 each), if given, are central
/// differences of this closed form (steps 1e-6 on the states, 1e-3 px on the pixels).
Eigen::Vector3d triangulateRays(const Pinhole& cam, const std::vector<Eigen::Matrix<double, 7, 1>>& states,
                                const std::vector<Eigen::Vector2d>& uvs,
                                std::vector<Eigen::Matrix<double, 3, 7>>* J_p_states = nullptr,
                                std::vector<Eigen::Matrix<double, 3, 2>>* J_p_uv = nullptr);

struct MonoSlamBotReport {
  int candidates = 0;          ///< features still being classified after the frame
  int decided_static = 0;      ///< classifications that ended static in this frame
  int decided_moving = 0;      ///< ... moving
  int given_up = 0;            ///< ... undecided for good
  int retested = 0;            ///< map features taken out of the map for a new classification
  int to_trackers = 0;         ///< map features handed to a tracker (oracle: truth says moving now)
  int triangulated = 0;        ///< static features mapped from their rays (map_triangulated)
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
  SE3 pose_;
  Mat6 pose_cov_ = Mat6::Zero();
  EgoMotion ego_;
  Frame slam_in_, moving_in_;
  std::vector<int> keyframes_;  // pose-clone handles, oldest first
  Vec3 last_keyframe_position_ = Vec3::Zero();
  std::vector<const FeatureMeasurement*> candidates_;
};

}  // namespace slam
