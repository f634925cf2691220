#pragma once
// MonoSLAM: an EKF over the 13-state constant-velocity camera and map features in one of the
// LandmarkModel parametrizations (inverse scaling by default), with undelayed initialisation
// from one pixel, known data association (the sensor's ids, gated all the same), feature
// management (map size, minimum matched features, new features in free image regions,
// deletion after repeated failed matches) and a health check each step. docs/monoslam.md.

#include <Eigen/Core>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "slam/core/frame.hpp"
#include "slam/ekf/ekf_state.hpp"
#include "slam/ekf/ekf_update.hpp"
#include "slam/ekf/innovation_health.hpp"
#include "slam/ekf/one_point_ransac.hpp"
#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/se3.hpp"
#include "slam/landmarks/landmark_model.hpp"
#include "slam/monoslam/constant_velocity.hpp"
#include "slam/monoslam/particle_candidates.hpp"
#include "slam/util/rng.hpp"

namespace slam {

struct MonoSlamOptions {
  LandmarkKind landmark = LandmarkKind::InverseScaling;  ///< parametrization of new features
  LandmarkPrior prior;                  ///< initialisation prior along the ray
  /// Davison's delayed initialisation (`landmark: particle_xyz`): a new feature is a ray with
  /// depth particles (ParticleCandidates) until its depth is known well enough, then an XYZ
  /// point; `landmark` is then Xyz. false: undelayed, from one pixel with `prior`.
  bool particle_depth_init = false;
  ParticleDepthOptions particle;        ///< the delayed initialisation's settings
  ConstantVelocityNoise process;        ///< camera acceleration noise
  double gate_probability = 0.999;      ///< individual-compatibility gate (chi-square, 2 dof)
  /// How a frame's measurements are fused: all those inside the gate (Gating), or 1-point
  /// RANSAC among those inside the gate (slam/ekf/one_point_ransac.hpp; docs/ekf.md).
  enum class UpdateMethod { Gating, OnePointRansac };
  UpdateMethod update_method = UpdateMethod::Gating;
  OnePointRansacOptions ransac;         ///< with OnePointRansac
  std::uint64_t ransac_seed = 0;        ///< raw seed of the hypotheses' stream (the run's "filter_ransac" stream)
  int max_landmarks = 100;              ///< map size cap (known target points included)
  int min_matched = 20;                 ///< initialise features while fewer were matched in a frame
  int max_new_per_frame = 5;            ///< new features per frame
  int grid_cols = 5;                    ///< free-region grid over the image
  int grid_rows = 4;
  /// Map maintenance (docs/monoslam.md, "Map maintenance"). Target number of visible
  /// features: while fewer map features (and particle candidates) are predicted inside the
  /// image, new ones are initialised as when fewer than min_matched were matched; once the
  /// grid's free cells are used up, each further one is the measurement farthest from every
  /// visible feature and measurement already taken (spread over the image). Still at most
  /// max_new_per_frame a frame. 0: off (min_matched alone). Typical 20.
  int target_visible = 0;
  /// A map feature predicted outside the image for this many consecutive frames may be
  /// forgotten (marginalised out, its id free to start again) when the map is full
  /// (max_landmarks) and a new feature is to be initialised; the one out of view the longest
  /// goes first. Without it a camera that leaves its map behind (forward motion) fills
  /// max_landmarks with features it will not see again and maps nothing new. 0: never.
  /// Typical 30 (1 s at 30 Hz).
  int forget_after_frames = 0;
  /// A feature deleted for failed matches (or a particle candidate given up) may be
  /// initialised again, as a new feature, this many frames after its deletion: an occluded
  /// point comes back when the occluder has passed. 0: never (retired for good). Typical 30.
  int reinit_after_frames = 0;
  double image_margin_px = 5.0;         ///< a prediction counts as visible this far inside the border [px]
  int judge_after = 10;                 ///< predictions before a feature's match ratio is judged
  double min_match_ratio = 0.5;         ///< below it the feature is deleted (Davison 2007)
  /// Civera's linearity index below which inverse depth becomes XYZ and anchored inverse
  /// scaling becomes the world form (Civera, Davison, Montiel 2008: 0.1)
  double linearity_threshold = 0.1;
  /// Inverse scaling only: start each feature anchored at the camera centre it was first seen
  /// from (7 parameters) and convert it to the 4-parameter world form once its linearity
  /// index is below linearity_threshold. false: the world
  /// form from the first pixel (Marzorati et al.'s original), which freezes w r0 at the
  /// prior mean of w (docs/landmarks.md, section 5; docs/results.md measures both).
  bool anchor_inverse_scaling = true;
  double converged_ratio = 0.1;         ///< converged: largest position sd below this fraction of the distance
  int full_psd_check_every = 0;         ///< every k-th frame also test P by LDLT (0: never; O(n^3))
  /// Persistent-inconsistency watch (MonoSLAMBOT's re-test of map features): a feature is
  /// reported in FrameReport::inconsistent when the sum of the individual chi-square values
  /// (2 dof each, accepted or gated) of its last consistency_window measurements exceeds the
  /// chi-square(2 x window) quantile of consistency_probability. 0: off. Typical 8.
  int consistency_window = 0;
  double consistency_probability = 0.9999;  ///< of the watch's windowed sum
  /// The watch's statistic over the window of w measurements, each innovation nu_k whitened
  /// by the Cholesky factor of its innovation covariance, z_k = L_k^-1 nu_k (the innovations
  /// of a consistent filter are white, so the z_k are independent N(0, I)):
  /// - ChiSquareSum: sum_k |z_k|^2 ~ chi-square(2w). Large for any excess: a persistent
  ///   bias, but also a single outlier or a covariance that is a little optimistic.
  /// - MeanInnovation: |sum_k z_k|^2 / w ~ chi-square(2). A feature that moves leaves a
  ///   persistent bias, which adds up over the window (noncentrality w |b|^2 on 2 dof instead
  ///   of 2w), while noise and a transient average out.
  enum class ConsistencyStatistic { ChiSquareSum, MeanInnovation };
  ConsistencyStatistic consistency_statistic = ConsistencyStatistic::MeanInnovation;
  /// The filter's own health check on its innovations, no truth needed: the windowed NIS test
  /// (slam/ekf/innovation_health.hpp). Its failure makes the filter "inconsistent", which does not
  /// stop it.
  InnovationHealthOptions health;
};

/// The camera's pose, rates and pose covariance in the NEES convention of docs/geometry.md.
struct CameraEstimate {
  double t = 0.0;
  SE3 T_wc;
  Eigen::Matrix<double, 6, 6> P_pose = Eigen::Matrix<double, 6, 6>::Zero();  ///< [dp ; dtheta]
  Eigen::Vector3d v_w{0, 0, 0};
  Eigen::Vector3d omega_c{0, 0, 0};
  /// Covariance of [v_w ; omega_c] (world-frame velocity, camera-frame angular velocity).
  Eigen::Matrix<double, 6, 6> P_rates = Eigen::Matrix<double, 6, 6>::Zero();
};

/// A map feature as a Euclidean point, when it can be one.
struct LandmarkEstimate {
  int id = -1;                    ///< feature id of the measurements
  LandmarkKind kind = LandmarkKind::InverseScaling;
  bool known = false;             ///< a known-target point
  bool euclidean = false;         ///< p_w and P_p are valid
  bool converged = false;         ///< euclidean and largest sd < converged_ratio x distance to the camera
  Eigen::Vector3d p_w{0, 0, 0};
  Eigen::Matrix3d P_p = Eigen::Matrix3d::Zero();
  int first_frame = 0;            ///< frame it was initialised in
};

/// What happened in the last update.
struct FrameReport {
  int frame = 0;
  int predicted_visible = 0;  ///< features predicted inside the image
  int measured = 0;           ///< of those, with a measurement
  int matched = 0;            ///< accepted by the gate and fused
  int gated = 0;              ///< rejected by the gate (1-point RANSAC: measured and not fused)
  int hypotheses = 0;         ///< 1-point RANSAC: hypotheses drawn
  std::vector<int> fused;     ///< ids of the measured features that were fused, ascending
  std::vector<int> rejected;  ///< ids of the measured features that were not fused, ascending
  int added = 0, deleted = 0, switched = 0;
  int forgotten = 0;          ///< features forgotten to make room (MonoSlamOptions::forget_after_frames)
  /// Ids deleted for failed matches (or candidates given up) and ids forgotten in this frame,
  /// ascending: MonoSLAMBOT classifies them again when they come back.
  std::vector<int> deleted_ids, forgotten_ids;
  double nis = 0.0;           ///< joint NIS of the fused batch
  int nis_dof = 0;
  int landmarks = 0;          ///< features in the map after the frame
  int candidates = 0;         ///< particle candidates (rays) after the frame
  FeatureInitCounts init;     ///< cumulative since the start of the run
  /// Map features whose last consistency_window innovations are jointly inconsistent
  /// (MonoSlamOptions::consistency_window); the filter keeps them, the caller decides.
  std::vector<int> inconsistent;
};

class MonoSlam {
 public:
  /// Camera state at time t0: pose, velocities and their standard deviations (13-state prior,
  /// uncorrelated; orientation sd in radians about each camera axis).
  struct InitialCamera {
    double t0 = 0.0;
    SE3 T_wc;
    Eigen::Vector3d v_w{0, 0, 0};
    Eigen::Vector3d omega_c{0, 0, 0};
    double sigma_position = 1e-3;         ///< [m]
    double sigma_orientation = 1e-3;      ///< [rad]
    double sigma_velocity = 0.1;          ///< [m/s]
    double sigma_angular_velocity = 0.1;  ///< [rad/s]
  };

  MonoSlam(const Pinhole& camera, const MonoSlamOptions& options, const InitialCamera& init);

  /// A feature of known position (a known target point), kept as an XYZ block, never deleted.
  void addKnownLandmark(int id, const Eigen::Vector3d& p_w, const Eigen::Matrix3d& P);

  /// Propagate the camera to time t (no-op for t equal to the current time).
  void predict(double t);
  /// Fuse the frame's measurements, manage the map.
  void update(const Frame& frame);

  /// Remove map feature id (its block is marginalised out). Unlike a deletion for failed
  /// matches the id is not retired: it may be initialised again. False for an unknown id or a
  /// known-target point.
  bool removeFeature(int id);
  /// True if feature id is in the map.
  bool hasFeature(int id) const { return features_.count(id) > 0; }
  /// True if feature id was deleted for failed matches and may not be initialised again
  /// (never, or not before reinit_after_frames have passed since its deletion).
  bool retired(int id) const;
  /// Suspend map feature id: it stays in the state (estimate and correlations, which later
  /// updates keep refining) but its measurements are ignored, it is not judged for failed
  /// matches, occupies no grid cell and is not watched, until resume(id) or removeFeature(id).
  /// MonoSLAMBOT suspends a feature while it is classified again, so that its measurements
  /// stay independent of the filter and a static verdict costs no re-initialisation.
  /// False for an unknown id or a known-target point.
  bool suspend(int id);
  /// Fuse feature id's measurements again, with a fresh consistency window. False if id is
  /// not a suspended map feature.
  bool resume(int id);
  /// True if feature id is in the map and suspended.
  bool suspended(int id) const;

  /// Active search: where each map feature should appear at the filter's current time (call
  /// predict(t) first), for those predicted inside the image: the predicted pixel and the
  /// innovation covariance S = H P H^T + sigma^2 I of a measurement with sd pixel_sigma [px].
  /// Suspended features are left out.
  /// Sorted by id. Cost O(features) (only the camera and feature blocks of P are touched).
  std::vector<MeasurementPrediction> predictMeasurements(double pixel_sigma) const;

  /// Stochastic cloning: a copy of the current camera pose [r ; q] as a block of its own,
  /// fully correlated with the state, which later updates keep refining through the
  /// correlations. Returns its handle. The classifier takes its rays at such clones, so that
  /// it has the joint covariance of the poses its rays come from (docs/classification.md).
  int addPoseClone();
  /// Marginalise a clone out (unknown handles are ignored).
  void removePoseClone(int handle);
  /// The clones' poses (as SE3) and their joint covariance (6m x 6m, POSE perturbation of
  /// each, in the order of `handles`). Precondition: every handle exists.
  void poseClones(const std::vector<int>& handles, std::vector<SE3>* poses, Eigen::MatrixXd* P) const;
  int poseCloneCount() const { return static_cast<int>(clones_.size()); }

  /// Local maps (slam/localmaps/): start the camera again at time t with the 13-state x and
  /// covariance P, uncorrelated with the map (its cross-covariances are set to zero).
  void restartCamera(double t, const Vec13& x, const Mat13& P);
  /// The camera's block in state(), and feature id's (-1 for an id not in the map).
  BlockId cameraBlock() const { return camera_block_; }
  BlockId featureBlock(int id) const;

  CameraEstimate camera() const;
  /// The map's features, suspended ones left out (they are not fused; MonoSLAMBOT is
  /// deciding whether they belong to the map).
  std::vector<LandmarkEstimate> landmarks() const;
  const FrameReport& report() const { return report_; }
  const EkfState& state() const { return state_; }
  /// The partially initialised features (options().particle_depth_init).
  const ParticleCandidates& candidates() const { return candidates_; }
  const MonoSlamOptions& options() const { return options_; }

  /// A numerical failure stops the filter; the run reports it.
  bool diverged() const { return !divergence_.empty(); }
  const std::string& divergence() const { return divergence_; }
  /// The windowed NIS test over the frames updated so far (MonoSlamOptions::health).
  const InnovationHealthReport& innovationHealth() const { return innovation_health_.report(); }

 private:
  struct MapFeature {
    BlockId block = -1;
    LandmarkKind kind = LandmarkKind::InverseScaling;
    bool known = false;
    int predicted = 0;
    int matched = 0;
    int first_frame = 0;
    int first_seen = 0;     // frame whose pixel started it (a candidate's ray, or its undelayed initialisation)
    int last_visible = 0;   // last frame it was predicted inside the image (or its first frame)
    bool updated = false;   // has had an accepted EKF update
    bool suspended = false;
    std::vector<Eigen::Vector2d> recent_z;  // consistency watch: last whitened innovations, oldest first
  };
  CameraPoseQ cameraPoseQ() const;
  /// S = H P H^T + sigma^2 I of a measurement of f predicted as pr, from the camera and
  /// feature blocks of P only.
  Eigen::Matrix2d innovationCovariance(const MapFeature& f, const LandmarkPrediction& pr, double sigma) const;
  void normaliseQuaternion();
  /// 1-point RANSAC over the frame's measurements z of features ids (uv: their pixels), in
  /// the form of the gating update's report (monoslam_ransac.cpp).
  UpdateReport updateOnePointRansac(const std::vector<Measurement>& z, const std::vector<int>& ids,
                                    const std::vector<const FeatureMeasurement*>& meas, const UpdateOptions& uo);
  void switchLinearFeatures();
  /// New features from the frame's unmapped measurements: one per free grid cell, then (up
  /// to `beyond_grid` more) the measurements farthest from everything in `occupied`.
  void initialiseFeatures(const Frame& frame, const std::vector<Eigen::Vector2d>& occupied, int beyond_grid);
  /// Make room for one new feature when the map is full: forget the feature out of view the
  /// longest, if for at least forget_after_frames. False if there is no room.
  bool makeRoom(int frame);
  /// Delayed initialisation's frame (after the map update): reweight, convert, give up; the
  /// remaining candidates' pixels are added to `occupied`.
  void updateCandidates(int frame, const std::map<int, const FeatureMeasurement*>& by_id,
                        std::vector<Eigen::Vector2d>* occupied);
  bool checkHealthy(int frame);

  Pinhole cam_;
  MonoSlamOptions options_;
  EkfState state_;
  BlockId camera_block_ = -1;
  double t_ = 0.0;
  std::map<int, MapFeature> features_;  // by feature id: ordered, so every pass is deterministic
  std::map<int, int> retired_;          // ids deleted for failed matches -> frame of the deletion
  std::map<int, BlockId> clones_;       // pose clones by handle
  int next_clone_ = 0;
  FrameReport report_;
  InnovationHealthMonitor innovation_health_;
  Rng ransac_rng_;  // 1-point RANSAC's hypotheses (MonoSlamOptions::ransac_seed)
  std::string divergence_;
  int frames_ = 0;
  int frame_index_ = 0;  // index of the frame being updated (the clock of reinit_after_frames)
  ParticleCandidates candidates_;
  FeatureInitCounts init_counts_;
};

}  // namespace slam
