#pragma once
// Static or moving? Each new feature is a candidate; its viewing rays (uncertain Plücker lines
// from the camera estimate and the pixel) are kept as parallax grows, and once enough are
// kept a chi-square test asks whether they meet in one point, as the rays of a static point
// do. The two-view epipolar test is the baseline beside it. docs/classification.md.

#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/projective.hpp"
#include "slam/geometry/se3.hpp"

namespace slam {

enum class MotionClass { Undecided, Static, Moving };
/// "undecided", "static", "moving".
const char* motionClassName(MotionClass c);

struct ClassifierOptions {
  /// `ray_bundle`: the rays' incidence in one point (2n - 3 dof, n = rays); `epipolar`: the
  /// epipolar distance of the second ray against the first (1 dof), the usual two-view test.
  enum class Method { RayBundle, Epipolar };
  Method method = Method::RayBundle;
  double alpha = 0.01;             ///< significance: probability of deciding `moving` for a static point
  double min_parallax_deg = 2.0;   ///< [deg] angle between a ray and the last kept one before it is kept
  /// [m, map units] camera travel since the last kept ray before a ray is kept. The ray angle
  /// alone is a poor proxy for the baseline of a moving point, whose own motion turns its ray:
  /// decided after little camera travel its rays nearly meet (docs/classification.md).
  double min_baseline = 0.0;
  int rays = 3;                    ///< rays of a ray-bundle decision (>= 3); the epipolar test takes two
  int max_frames = 90;             ///< frames after the first ray without a decision: given up (undecided)
  double max_condition = 1e8;      ///< ray bundle: a worse-conditioned intersection waits for more parallax
  /// Ray bundle: rays that meet closer than this to a camera centre (or behind it) are not a
  /// static point's [m, map units]: a point moving past a camera that barely translates gives
  /// rays that all pass near the camera centre, and meet there. Typical: the sensor's min depth.
  double min_depth = 0.2;
  /// Re-opening a given-up candidate (docs/classification.md, section 2, "Given up, then
  /// re-opened"): it is classified again from scratch (cause "parallax") once its viewing
  /// ray has turned, since the give-up, by the parallax a decision needs, (rays - 1) x
  /// min_parallax_deg (one min_parallax_deg for the epipolar test), while the camera
  /// travelled (rays - 1) x min_baseline. A feature given up for lack of parallax (far ahead
  /// of a camera moving forward) is so tried again when it has come near enough for the
  /// parallax a decision takes. false: given up for good (the default: in room_walkers it
  /// made no difference to the camera's consistency, docs/results.md). Typical true for a
  /// camera that moves forward.
  bool reopen_on_parallax = false;
  /// Frames after a give-up after which a candidate is classified again whatever the
  /// parallax (cause "wait"). 0: never. Typical: max_frames.
  int reopen_after_frames = 0;
};

/// One classification of one feature (a re-test starts a new one, attempt + 1).
struct ClassificationRecord {
  int id = -1;
  int attempt = 0;              ///< 0 at first sight, then one more per re-test
  /// Why this attempt: empty for the first, else the cause given to restart() ("inconsistent":
  /// the map's consistency watch; "stale": a static decision that waited too long for the map;
  /// "parallax", "wait": a given-up candidate re-opened; "lost", "reentered": a feature the map
  /// deleted or forgot, seen again).
  std::string cause;
  int first_frame = -1;         ///< frame of the first ray
  int last_frame = -1;          ///< frame of the last observation
  int decision_frame = -1;      ///< frame of the decision, or of giving up; -1 while pending
  MotionClass decision = MotionClass::Undecided;
  bool given_up = false;        ///< undecided for good: max_frames passed
  std::string reason;           ///< why undecided ("parallax", "conditioning"), or why moving without the
                                ///< statistic: "behind" (rays meet behind a camera), "near" (closer than min_depth)
  int rays = 0;                 ///< rays kept so far
  double parallax_deg = 0.0;    ///< angle between the first and the last kept ray [deg]
  double T = NAN;               ///< the test statistic of the decision
  int dof = 0;                  ///< its degrees of freedom
  double threshold = NAN;       ///< chi-square(dof) quantile of 1 - alpha
  bool pending() const { return decision == MotionClass::Undecided && !given_up; }
};

class FeatureClassifier {
 public:
  FeatureClassifier(const Pinhole& cam, const ClassifierOptions& options);

  /// One observation of feature id at `frame` from the camera pose T_wc with covariance
  /// P_pose (POSE perturbation; zero for a known camera) and pixel noise sigma [px]. Starts a
  /// record at the first observation; a decided or given-up record ignores further ones.
  /// With a pose provider (setPoseProvider) rays are kept only at keyframes (keyframe >= 0)
  /// and P_pose is not used. Returns the record after the observation.
  const ClassificationRecord& observe(int id, int frame, const SE3& T_wc, const Mat6& P_pose,
                                      const Eigen::Vector2d& uv, double sigma, int keyframe = -1);

  /// Correlated rays: provider(keyframes, &poses, &P) gives the current estimates of the
  /// keyframes' camera poses and their joint covariance (6m x 6m, POSE perturbation), e.g.
  /// MonoSlam::poseClones. Decisions then use the joint covariance of all their rays, and the
  /// rays from the current pose estimates of their keyframes.
  using PoseProvider = std::function<void(const std::vector<int>& keyframes, std::vector<SE3>* poses, Eigen::MatrixXd* P)>;
  void setPoseProvider(PoseProvider provider) { provider_ = std::move(provider); }
  /// A keyframe goes away: pending candidates lose their rays from it.
  void dropKeyframe(int keyframe);
  /// True if a pending candidate has a ray from this keyframe.
  bool keyframeInUse(int keyframe) const;

  /// Classify feature id again from its next observation on (its current record is kept in
  /// the history): for a map feature whose innovations turned inconsistent.
  void restart(int id, const std::string& cause = "inconsistent");
  /// A given-up candidate observed again at `frame` from T_wc at pixel uv: true, and its
  /// record closed as by restart(), if ClassifierOptions' re-open rule says it is due; the
  /// next observe() then starts a new classification. False for any other record.
  bool reopenIfDue(int id, int frame, const SE3& T_wc, const Eigen::Vector2d& uv);
  /// True if given-up candidates may be re-opened (ClassifierOptions::reopen_*).
  bool reopens() const { return options_.reopen_on_parallax || options_.reopen_after_frames > 0; }
  /// The current decision for id (Undecided for an unknown id).
  MotionClass decision(int id) const;
  /// The current record of id, or nullptr.
  const ClassificationRecord* record(int id) const;

  /// Features whose classification is pending.
  int pendingCount() const;
  /// Every record, closed ones (re-tested) and current ones, ordered by (id, attempt).
  std::vector<ClassificationRecord> records() const;
  const ClassifierOptions& options() const { return options_; }

 private:
  struct KeptRay {
    int frame = 0;
    int keyframe = -1;
    SE3 T_wc;
    Mat6 P_pose;
    Eigen::Vector2d uv;
    double sigma = 1.0;
    Eigen::Vector3d d_w;  // unit direction
    UncertainLine line;
  };
  struct Candidate {
    ClassificationRecord rec;
    std::vector<KeptRay> rays;
    bool ray_due = false;  // the threshold was crossed: keep the next observation
    int due_frame = -1;    // frame of the crossing
    Eigen::Vector3d giveup_d_w{0, 0, 0};  // given up: the viewing ray (unit) and camera centre then
    Eigen::Vector3d giveup_t_w{0, 0, 0};
  };
  void decide(Candidate* c, int frame);
  void decideCorrelated(Candidate* c, int frame);
  void finish(Candidate* c, int frame, const std::vector<SE3>& poses, const Vec3* p_w);
  PoseProvider provider_;

  Pinhole cam_;
  ClassifierOptions options_;
  double cos_parallax_ = 1.0;
  std::map<int, Candidate> current_;
  std::vector<ClassificationRecord> closed_;
  std::map<int, int> next_attempt_;
  std::map<int, std::string> next_cause_;
};

}  // namespace slam
