#pragma once
// One scenario run with its estimator: a run source (the simulation, or a recorded folder)
// gives the events and the truth, the run loop (sim/run_loop.cpp) feeds the estimator that
// sim::makeEstimator built and the scorer compares it with the truth (NEES, NIS, errors), and
// the writers put the run's files in a folder (docs/output-formats.md). A diverging filter
// ends the run early and is reported, never fatal.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/image_sensor.hpp"
#include "sim/scenario.hpp"
#include "sim/scoring/classification.hpp"
#include "sim/scoring/frame_metrics.hpp"
#include "sim/scoring/scorer.hpp"
#include "sim/world.hpp"
#include "slam/estimator/estimator.hpp"
#include "slam/geometry/se3.hpp"
#include "slam/localmaps/local_maps_estimator.hpp"
#include "slam/planar/planar_estimator.hpp"

namespace sim {

/// Everything the image mode shows of one frame, for overlays (RunOptions::on_image_frame).
/// Pointers are valid during the call only.
struct ImageFrameView {
  int frame = 0;
  double t = 0.0;
  const render::RenderedImage* image = nullptr;               ///< the rendered frame
  const slam::SE3* T_wc = nullptr;                            ///< the true camera pose it was rendered from
  const slam::Frame* measurements = nullptr;                  ///< what the estimator got (target included)
  const std::vector<slam::MeasurementPrediction>* predictions = nullptr;  ///< the map's search regions
  const std::vector<ImageMeasurementTruth>* truth = nullptr;  ///< of the front-end measurements
  const slam::Estimator* estimator = nullptr;                 ///< after the frame (roles of the features)
  int targets = 0;                                            ///< ids below are the known target's
};

/// What the estimator made of one sensor's events (summary.json "sensors").
struct SensorUse {
  int id = 0;
  slam::SensorKind kind = slam::SensorKind::Camera;
  long events = 0;   ///< events of the stream given to the estimator
  long used = 0;     ///< of which the estimator took (Estimator::process returned true)
};

/// A local-map filter's global map at the end of the run, scored against the truth
/// (docs/localmaps.md sec. 6; files global_base_frames.csv, global_features.csv, local_maps.csv).
struct LocalMapsResult {
  std::string method;   ///< "joined" or "base_frames"
  int max_features = 0;
  std::vector<slam::GlobalBaseFrame> base_frames;
  std::vector<slam::SE3> base_frame_truth;   ///< the true camera pose at the frame each was created
  std::vector<double> base_frame_nees;       ///< 6 dof; NaN for B_0 (the world frame, zero covariance)
  std::vector<slam::GlobalFeature> features;
  std::vector<Eigen::Vector3d> feature_truth;
  std::vector<double> feature_nees;          ///< 3 dof
  std::vector<slam::LocalMapRecord> maps;    ///< every local map, features in its base frame
  double global_seconds = 0.0;               ///< time in the global level [s]; not deterministic
};

/// The moving-object mask of an image-mode run against the renderer's id buffer
/// (changedetection.net counts over the scored frames) and against the tracks' truth.
struct MaskRunStats {
  long pixel_tp = 0, pixel_fp = 0, pixel_fn = 0;  ///< foreground pixels on / off moving objects, missed object pixels
  int frames_scored = 0;
  int new_references = 0;            ///< reference views started (the first frame's included)
  double registration_rms_sum = 0;   ///< sum over frames with a registration of its RMS [grey levels]
  int registration_frames = 0;
  /// Tracks with truth: called moving by the mask (slam::ActiveSearchEstimator::maskedIds) or
  /// not, against lying on a moving object or not.
  int track_tp = 0, track_fp = 0, track_fn = 0, track_tn = 0;
  long held_mapped = 0, withheld_new = 0;  ///< slam::MaskGateCounts
};

struct RunResult {
  std::uint64_t run = 0;
  std::string estimator;         ///< what ran (slam::Estimator::name)
  std::vector<std::string> truth_hooks;  ///< the estimator's named uses of the truth (sim/estimator_factory.hpp)
  std::vector<SensorUse> sensors;        ///< per sensor and kind, in order of first event
  bool camera_estimated = true;  ///< false for estimator type `bot` (the camera is known)
  /// A planar robot's estimator (slam::Estimator::planarPose): pose NEES of 3 dof (position 2,
  /// heading 1), landmark NEES of 2 (summary.json "nees_dof").
  bool planar = false;
  bool gauge_fixed = false;      ///< a known target fixes frame and scale
  std::string gauge;             ///< the estimator's own gauge statement (EstimatorSetup::gauge), if any
  bool diverged = false;
  int diverged_frame = -1;
  std::string divergence;        ///< the filter's reason
  /// The estimator's windowed NIS test at the end of the run (slam::InnovationHealthReport; not
  /// enabled for an estimator without one): inconsistent runs are scored to the end.
  slam::InnovationHealthReport innovation_health;
  /// The map filter's feature initialisation counters at the end (summary.json "feature_init").
  slam::FeatureInitCounts feature_init;
  std::vector<FrameMetrics> frames;
  std::vector<slam::SE3> truth;                         ///< true T_wc per frame
  std::vector<slam::CameraEstimate> estimate;           ///< per frame until divergence
  std::vector<slam::LandmarkEstimate> final_landmarks;  ///< the map at the end
  std::vector<Eigen::Vector3d> final_landmark_truth;    ///< true position of each (moving: at the end)
  std::vector<int> final_landmark_object;               ///< -1 static, else object index
  std::vector<double> final_landmark_speed;             ///< true speed of each at the end [m/s]
  std::vector<TrackerTrace> watched;  ///< per frame, when RunOptions::watch_feature >= 0
  /// RunOptions::record_trackers and an estimator with trackers: every tracker after every
  /// scored frame (trackers.csv); `tracker_records` is then filled.
  bool trackers_recorded = false;
  std::vector<TrackerRecord> tracker_records;
  bool classified = false;       ///< estimator type `monoslambot`: `classification` is filled
  std::vector<ClassifiedFeature> classification;  ///< every classification record, with its truth
  /// estimator.local_maps: the global map at the end (empty otherwise, or after divergence).
  std::optional<LocalMapsResult> local_maps;
  /// Planar EKF-SLAM with estimator.association other than known: what the association did.
  std::optional<slam::AssociationCounts> association;
  /// A planar robot with truth: box2d (docs/planar-slam.md, section 15.5): the control steps in
  /// which it touched something and those in which it touched a moving object; with
  /// robot.objects their states at every scan (truth_objects.csv), frame by frame (the frames'
  /// times are those of `frames`).
  struct PlanarBody {
    int collision_steps = 0, object_collision_steps = 0;
    std::vector<std::vector<ObjectState>> objects;       ///< per frame, per object
  };
  std::optional<PlanarBody> planar_body;
  double seconds = 0.0;          ///< filter time (predict + update) of the whole run [s]; not deterministic
  bool image = false;            ///< sensor type `image`: the image_* members are filled
  std::vector<ImageMeasurementRecord> image_measurements;  ///< every front-end measurement
  std::vector<ImageTrackRecord> image_tracks;              ///< every track, by id
  double render_seconds = 0.0, frontend_seconds = 0.0;     ///< image mode [s]; not deterministic
  /// Image mode: distinct front-end tracks that were in the map at the end of some frame, and
  /// how many of them lie on a moving object (by their truth).
  int image_ever_mapped = 0, image_ever_mapped_moving = 0;
  /// Image mode with sensor.moving_mask (or a mask cue): what the mask did and how it scores.
  std::optional<MaskRunStats> mask;
};

struct RunOptions {
  std::uint64_t run = 0;                        ///< run index of the random streams
  std::function<void(int, int)> progress;       ///< (frames done, total), may be empty
  int watch_feature = -1;                       ///< feature id whose tracker is traced per frame (-1: none)
  /// Keep every tracker's estimate, covariance, truth and NEES per frame (trackers.csv; `run`
  /// and `replay`, not the runs of a batch: about 0.8 kB a tracker and frame).
  bool record_trackers = false;
  std::function<void(const ImageFrameView&)> on_image_frame;  ///< image mode: called after each frame, may be empty
};

/// The true world position and velocity of feature `id` at the current frame of `world`
/// ([p_w ; v_w]; a static point has zero velocity). False when id is not a feature of the
/// world (the projection sensor's ids; image features: ImageSensor::featureState).
bool featureTruth(const World& world, int id, slam::Vec6* y);

/// Simulate and estimate one run of the scenario.
RunResult runEstimator(const Scenario& scenario, const RunOptions& options);

class RunSource;
/// Estimate and score one run from a source of events and truth (sim/run_loop.cpp).
RunResult runFromSource(const Scenario& scenario, RunSource& source, const RunOptions& options);

/// The run's figures for summary.json (deterministic: no timing).
nlohmann::json runSummary(const Scenario& scenario, const RunResult& r);

/// Write the run's files into `dir` (complete or not at all). timing.json holds the only
/// non-deterministic figures.
void writeRunDirectory(const Scenario& scenario, const RunResult& r, const std::string& dir, bool overwrite);

}  // namespace sim
