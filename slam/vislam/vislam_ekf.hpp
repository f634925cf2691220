#pragma once
// The visual-inertial EKF on SE(3) (docs/vislam.md, "The estimator"): the IMU pose T_wi on
// SE(3), perturbed on the right in the Lie algebra, predicted with the body twist [v_b ; w_b]
// held over each interval (or integrated with the mean of two samples), and landmarks (world-frame
// XYZ, or anchored inverse depth with the anchor poses in the state) updated with rectified
// stereo pixels. One state layout [xi (6) ; m_1 .. m_N (3 each)] (plus 6 per anchor) serves four
// modes: dead reckoning, localisation on a known map, mapping on known poses, and joint SLAM
// with a bounded map (at most max_landmarks in the state; one not fused for drop_after_frames
// frames leaves it, its estimate kept for the output map). A frame's accepted measurements are
// fused in one stacked update whose cross-covariances P H^T and innovation covariance S come
// from the blocks each measurement touches (pose, landmark, anchor), never from a dense H.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "slam/ekf/innovation_health.hpp"
#include "slam/estimator/estimator.hpp"
#include "slam/geometry/se3.hpp"
#include "slam/vislam/stereo_model.hpp"

namespace slam {

enum class VislamMode {
  DeadReckoning,  ///< prediction only; stereo frames only advance time
  Localize,       ///< pose only, updated against a known landmark map given up front
  Map,            ///< landmarks only, on the poses of KnownPose events (or dead-reckoned ones)
  Slam,           ///< joint pose and landmarks, 6 + 3N
};

/// "dead_reckoning", "localize", "map", "slam".
const char* vislamModeName(VislamMode m);

/// How the filter defines the error of its state (docs/vislam.md, "Error forms").
enum class VislamErrorForm {
  /// The right-invariant error of SE_{1+N}(3) (Barrau and Bonnabel 2015): the pose error on the
  /// LEFT, T_true = exp(xi^) T (world frame), and each landmark's error with the same rotation,
  /// m_true = Exp(phi) m + Jl(phi) dm. The global transformation of pose and map, which stereo
  /// vision cannot observe, is then the constant direction set N = [I 0; 0 I; I 0; ...] of
  /// the error, annihilated by every linearised measurement at any estimate: the linearised
  /// filter gains no information along it. F = I; first_estimate_jacobians and
  /// reset_covariance do not apply.
  Invariant,
  /// The body-frame error T_true = T exp(xi^) with additive landmark errors m_true = m + dm:
  /// its unobservable directions depend on the estimate, and the linearised filter gains
  /// spurious information along them (docs/vislam.md measures it).
  Body,
};

/// "invariant", "body".
const char* vislamErrorFormName(VislamErrorForm f);

/// How the state holds a landmark (docs/vislam.md, "Anchored inverse-depth landmarks").
enum class VislamLandmarks {
  /// World-frame XYZ, from the stereo triangulation of its first observation.
  Xyz,
  /// Anchored inverse depth psi = [alpha, beta, rho] in the camera pose of the frame that first
  /// saw it; that pose is cloned into the state as the anchor (6 dof, one per frame with new
  /// landmarks, shared by them, removed with its last landmark). psi is linear in the pixels of
  /// the first observation, so the initial Gaussian is exact, and the measurement function stays
  /// nearly linear over psi's uncertainty at any depth; XYZ is far from Gaussian once the depth sd
  /// is a few percent of the depth. Invariant error form only.
  AnchoredInverseDepth,
};

/// "xyz", "anchored_inverse_depth".
const char* vislamLandmarksName(VislamLandmarks l);

/// How the filter integrates the body twist between two BodyVelocity samples.
enum class VislamTwistIntegration {
  /// Each sample held until the next (zero-order hold): error O(tau) per interval where the
  /// twist changes.
  Hold,
  /// When a sample arrives, the interval since the previous one is integrated with their mean,
  /// exp(tau (u_k + u_k+1) / 2) (the trapezoidal rule on the twist; O(tau^2) per interval). A
  /// stereo frame between two samples is predicted to its time with the held sample and the
  /// rest of the interval with the mean.
  Trapezoid,
};

/// "hold", "trapezoid".
const char* vislamTwistIntegrationName(VislamTwistIntegration t);

/// Which sensor a KnownPose event's pose is of (Map mode).
enum class KnownPoseFrame {
  Camera,  ///< KnownPose::T_wc is the left camera's pose (converted with T_imu_cam)
  Imu,     ///< KnownPose::T_wc is the IMU's pose T_wi
};

struct VislamOptions {
  VislamMode mode = VislamMode::Slam;
  /// The error the covariance is of (VislamErrorForm). Body by default: the invariant form
  /// removes the spurious information along the global transformation but is not yet
  /// consistent over all 50-run batches either (docs/vislam.md, "Error forms").
  VislamErrorForm error_form = VislamErrorForm::Body;
  /// Process noise rate of the twist [rho ; phi] (6x6, PSD): an interval of tau seconds adds
  /// tau Jr W Jr^T to the pose covariance (Jr = Jr_SE3(tau u)). For white velocity samples of
  /// covariance Sigma_u held over Delta seconds each, W = Delta Sigma_u [(m/s)^2 s, (rad/s)^2 s].
  /// Default: 0.05 m/s and 0.005 rad/s sd per axis at 10 Hz.
  Mat6 W = defaultW();
  /// Test size of the individual chi-square gate of each stereo measurement (3 dof, see
  /// docs/vislam.md); <= 0 turns the gate off. Typical 1e-3.
  double gate_alpha = 1e-3;
  /// Landmarks farther than this are not used: disparities below fx b / max_depth are rejected
  /// [m]. Typical 60 for KITTI.
  double max_depth = 100.0;
  /// A rectified pair sees a point on one row: |vL - vR| above this is rejected [px]. Typical 2.
  double max_vertical_px = 2.0;
  /// Landmarks in the state at most (Map and Slam modes). Typical 200.
  int max_landmarks = 200;
  /// A landmark not fused for this many consecutive frames leaves the state [frames], >= 1.
  int drop_after_frames = 10;
  /// The grid over the left image that spreads new landmarks (one new landmark per cell and
  /// frame; cells with the fewest landmarks first). Typical 16 x 8.
  int grid_cols = 16;
  int grid_rows = 8;
  /// Sensor of KnownPose events.
  KnownPoseFrame known_pose_frame = KnownPoseFrame::Camera;
  /// Body error form: after each update carry the pose covariance to the tangent at the
  /// corrected pose, P <- G P G^T with G = Jr_SE3(dxi) (the ESKF reset). Second order; on by
  /// default.
  bool reset_covariance = true;
  /// Body error form: evaluate each landmark's measurement Jacobians at its first estimate (the triangulated
  /// point) instead of the current one: the first-estimates Jacobian EKF of Huang, Mourikis and
  /// Roumeliotis (2008), which keeps the unobservable global pose of SLAM unobservable in the
  /// linearised filter (docs/vislam.md measures both). The innovation uses the current estimate.
  bool first_estimate_jacobians = true;
  /// Gauss-Newton iterations of each frame's update (the iterated EKF): 1 is the EKF; k > 1
  /// relinearises the measurements k - 1 times at the corrected estimate before P is updated
  /// (docs/vislam.md, "Iterated update"). Stops early once a step moves the state by less than
  /// iteration_tolerance (the largest component of the error-coordinate change).
  int update_iterations = 1;
  /// Landmark parametrization (VislamLandmarks). AnchoredInverseDepth needs error_form Invariant.
  VislamLandmarks landmarks = VislamLandmarks::Xyz;
  /// Integration of the twist between samples (VislamTwistIntegration).
  VislamTwistIntegration twist_integration = VislamTwistIntegration::Hold;
  double iteration_tolerance = 1e-9;
  /// Every k-th frame also test the whole P for positive semi-definiteness by LDLT (O(n^3));
  /// 0: never (the pose block is tested every frame).
  int full_psd_check_every = 0;
  /// A landmark estimate is "converged" when its largest sd is below this fraction of its
  /// distance to the camera.
  double converged_ratio = 0.1;
  /// The windowed NIS test of the filter's innovations (slam/ekf/innovation_health.hpp).
  InnovationHealthOptions health;

  static Mat6 defaultW();
};

/// Empty if the options are usable, else what is wrong, naming the field.
std::string validateVislamOptions(const VislamOptions& o);

/// What a frame did, and the rejections counted per reason (per frame and since the start).
struct VislamRejections {
  int non_positive_disparity = 0;  ///< uL - uR <= 0
  int too_far = 0;                 ///< 0 < disparity < fx b / max_depth
  int vertical_mismatch = 0;       ///< |vL - vR| > max_vertical_px
  int behind_camera = 0;           ///< a known landmark predicted at depth <= 0
  int gated = 0;                   ///< failed the chi-square gate
  int total() const { return non_positive_disparity + too_far + vertical_mismatch + behind_camera + gated; }
  void add(const VislamRejections& o);
};

struct VislamFrameReport {
  int frame = -1;
  int measured = 0;   ///< features in the frame
  int matched = 0;    ///< of landmarks in the state (or the known map), measured and fused
  int added = 0;      ///< new landmarks
  int dropped = 0;    ///< landmarks that left the state
  int landmarks = 0;  ///< landmarks in the state after the frame
  double nis = 0.0;   ///< joint NIS of the fused measurements
  int nis_dof = 0;    ///< its dof (3 per fused measurement)
  int iterations = 0; ///< Gauss-Newton iterations of the update (0: nothing fused)
  VislamRejections rejected;  ///< this frame's
};

/// The linearisation of the last frame, for checks of the filter's observability (the error
/// form's transitions and measurement Jacobians exactly as the filter used them).
struct VislamLinearisation {
  /// Pose block of the error transition from the previous frame's posterior to this frame's
  /// prior (the product of the prediction F's; the landmark block is I).
  Mat6 F = Mat6::Identity();
  /// Pose block of the transition at this frame's update (the covariance reset; I if none).
  Mat6 G = Mat6::Identity();
  struct Row {
    int id = -1;        ///< landmark id
    bool in_state = false;  ///< a state landmark (else a known one)
    Mat36 H_T;          ///< reduced Jacobian w.r.t. the pose error
    Mat3 H_m;           ///< w.r.t. the landmark error (XYZ, or psi when anchored)
    bool anchored = false;  ///< an anchored inverse-depth landmark
    Mat36 H_A = Mat36::Zero();  ///< anchored: w.r.t. its anchor's (left) error; H_T = -H_A
  };
  std::vector<Row> rows;  ///< the fused measurements
};

class VislamEkf : public Estimator {
 public:
  /// The IMU pose at t0 and its covariance in the right Lie perturbation T exp(xi^),
  /// xi = [rho ; phi] (whatever the error form).
  struct InitialPose {
    double t0 = 0.0;
    SE3 T_wi;
    Mat6 P = Mat6::Zero();
  };

  /// Throws std::invalid_argument on an invalid rig or options (their messages).
  VislamEkf(const StereoRig& rig, const VislamOptions& options, const InitialPose& init);

  /// Localize mode: a landmark of the known map, with the covariance of its position (added to
  /// each measurement's noise; 0 for an exact map). Ignored in the other modes.
  void addKnownLandmark(int id, const Vec3& m_w, const Mat3& P = Mat3::Zero());

  std::string name() const override;
  void advance(double t) override;
  bool process(const SensorEvent& event) override;
  FeatureRole role(int id) const override;
  std::optional<CameraEstimate> camera() const override;
  /// Landmarks in the state and those that left it (their estimate when they left), by id;
  /// the known map in Localize mode.
  std::vector<LandmarkEstimate> landmarks() const override;
  EstimatorFrameReport frameReport() const override;
  EstimatorHealth health() const override;

  /// The IMU pose and its covariance in the right Lie perturbation T exp(xi^) (InitialPose's).
  const SE3& imuPose() const { return T_wi_; }
  Mat6 imuCovariance() const;
  /// The whole covariance of the filter's error [xi ; dm_1 .. dm_N] in its error form
  /// (dim() x dim()), landmarks in stateIds() order. With anchored landmarks the blocks are
  /// the pose, then anchors (6) and landmarks (psi, 3) in the order they were added.
  Eigen::MatrixXd covariance() const;

  /// Ids of the landmarks in the state, in state order.
  std::vector<int> stateIds() const;
  const VislamFrameReport& report() const { return report_; }
  /// The last frame's linearisation (VislamLinearisation).
  const VislamLinearisation& linearisation() const { return lin_; }
  /// Rejections since the start.
  const VislamRejections& rejectedTotal() const { return rejected_total_; }
  /// Tangent dimension of the state (6 + 3 x landmarks in the state + 6 x anchors).
  int dim() const { return n_; }
  bool diverged() const { return !divergence_.empty(); }
  const std::string& divergence() const { return divergence_; }

 private:
  struct Slot {
    int id = -1;
    int off = 0;      // first row in the state
    int anchor = -1;  // index in anchors_; -1: an XYZ landmark
    Vec3 psi = Vec3::Zero();  // anchored: [alpha, beta, rho] in the anchor camera
    Vec3 m_w = Vec3::Zero();  // world point (anchored: from the anchor and psi, rho != 0)
    Vec3 m_first = Vec3::Zero();  // first estimate, where its Jacobians are evaluated (FEJ)
    int first_frame = 0;
    int last_fused = 0;
  };
  struct Anchor {
    SE3 T_wa;         // the left camera's pose when it was cloned
    int off = 0;      // first row in the state
    int frame = 0;
    int users = 0;    // landmarks anchored to it
  };
  struct Observation;  // a frame's measurement of a landmark in the state, before the update
  void predictTo(double t);
  void predictTo(double t, const Vec6& u);
  void processFrame(const StereoFrame& frame);
  void setKnownPose(const KnownPose& kp);
  void fuse(std::vector<Observation>& obs);
  /// Innovation and Jacobians of `o` at the pose T and landmark m_w (m_w ignored for a known one).
  /// Anchored landmarks: at the anchor pose T_wa and psi (m_w unused).
  void linearise(Observation& o, const SE3& T, const Vec3& m_w, const SE3& T_wa, const Vec3& psi) const;
  /// The innovation covariance of one observation from the blocks of P it touches.
  Mat3 innovationCovariance(const Observation& o) const;
  /// The pose and landmarks moved by the error-coordinate correction dx (length n_) from the
  /// current ones, as the update applies it.
  SE3 correctedPose(const Eigen::VectorXd& dx) const;
  Vec3 correctedLandmark(int slot, const Eigen::VectorXd& dx) const;  // an XYZ slot
  Vec3 correctedPsi(int slot, const Eigen::VectorXd& dx) const;
  SE3 correctedAnchor(int anchor, const Eigen::VectorXd& dx) const;
  /// Appends a block of `size` rows to the state (growing the storage), returns its offset.
  int appendBlock(int size);
  /// Removes the given slots, and the anchors left without landmarks, keeping the order of
  /// the remaining blocks.
  void compact(const std::vector<int>& slots);
  bool anchored() const { return options_.landmarks == VislamLandmarks::AnchoredInverseDepth; }
  void dropStale(int frame);
  void removeSlot(int k);
  void addLandmarks(const StereoFrame& frame, const std::vector<int>& candidates,
                    const std::vector<Eigen::Vector2d>& occupied);
  void addLandmark(const StereoFeature& f, int frame);
  LandmarkEstimate estimateOf(int id, const Vec3& m_w, const Mat3& P, int first_frame) const;
  bool checkHealthy(int frame);
  int offsetOf(int k) const { return slots_[static_cast<std::size_t>(k)].off; }
  bool invariant() const { return options_.error_form == VislamErrorForm::Invariant; }
  /// Slot k's position covariance (additive error), from the error form's blocks of P.
  Mat3 landmarkCovariance(int k, const Eigen::MatrixXd& P) const;

  StereoRig rig_;
  VislamOptions options_;
  double min_disparity_ = 0.0;
  double gate_ = 0.0;  // chi-square(3) threshold, 0: off
  double t_ = 0.0;
  Vec6 u_ = Vec6::Zero();  // held body twist
  bool have_u_ = false;    // a BodyVelocity sample has arrived
  SE3 T_wi_;
  Eigen::MatrixXd P_;      // storage; the state uses the top-left n_ x n_ corner
  int n_ = 6;
  std::vector<Slot> slots_;            // landmarks in the state, in state order
  std::vector<Anchor> anchors_;        // anchored landmarks' anchor poses, in state order
  int anchor_of_frame_ = -1;           // the anchor cloned in the current frame (-1: none yet)
  std::map<int, int> slot_of_;         // id -> index in slots_
  std::map<int, LandmarkEstimate> left_state_;  // landmarks that left the state, by id
  struct Known {
    Vec3 m_w;
    Mat3 P;
  };
  std::map<int, Known> known_;
  VislamFrameReport report_;
  VislamLinearisation lin_;
  Mat6 F_since_frame_ = Mat6::Identity();
  // Invariant form: the world-frame pose noise of the predictions since the last flush. It moves
  // the landmark errors too (each is defined with the pose's rotation error), so it enters the
  // whole P as L Q L^T with L = [I ; [0, [m_i]x] ...]; applied once per frame (flushNoise).
  Mat6 Q_pending_ = Mat6::Zero();
  void flushNoise();
  /// L (n x 6): how a world-frame pose noise enters the invariant error of the state.
  Eigen::MatrixXd noiseMap() const;
  VislamRejections rejected_total_;
  InnovationHealthMonitor innovation_health_;
  std::string divergence_;
  int frames_ = 0;
};

}  // namespace slam
