#pragma once
// One scenario run with an estimator: the simulation feeds MonoSLAM frame by frame, the
// scorer compares its camera and map with the truth (NEES, NIS, errors) and the writers
// put the run's files in a folder (docs/output-formats.md). A diverging filter ends the
// run early and is reported, never fatal.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/image_sensor.hpp"
#include "sim/scenario.hpp"
#include "sim/scoring/classification.hpp"
#include "sim/world.hpp"
#include "slam/bot/tracker_bank.hpp"
#include "slam/geometry/se3.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "slam/monoslambot/monoslambot.hpp"

namespace sim {

/// Scores of one frame. NaN where a value does not apply (after divergence, nothing scored).
struct FrameMetrics {
  int frame = 0;
  double t = 0.0;
  double nees_pose = NAN, nees_position = NAN, nees_orientation = NAN;  ///< camera NEES, 6, 3, 3 dof
  double nis = NAN;             ///< joint NIS of the fused measurements
  int nis_dof = 0;
  double error_position = NAN;     ///< |p_true - p_est| [m]
  double error_orientation = NAN;  ///< |Log(R_est^T R_true)| [rad]
  double sd_position = NAN;        ///< sqrt(trace) of the position covariance [m]
  double sd_orientation = NAN;     ///< sqrt(trace) of the orientation covariance [rad]
  int predicted_visible = 0, measured = 0, matched = 0, gated = 0;
  int landmarks = 0, added = 0, deleted = 0, switched = 0;
  int landmarks_scored = 0;        ///< converged static map features scored this frame
  double landmark_nees_sum = 0.0;  ///< sum of their NEES (3 dof each)
  double landmark_error_rms = NAN; ///< RMS of their position errors [m]
  // Bearing-only trackers (zero / NaN when there are none).
  int trackers = 0;                ///< trackers after the frame
  int tracker_created = 0, tracker_deleted = 0, tracker_updated = 0, tracker_gated = 0;
  int trackers_scored = 0;         ///< trackers with a finite world estimate, scored this frame
  double tracker_nees_sum = 0.0;   ///< sum of their NEES (6 dof each: world position and velocity)
  double tracker_error_position_rms = NAN;  ///< RMS over the scored trackers of |p_true - p_est| [m]
  double tracker_error_velocity_rms = NAN;  ///< RMS of |v_true - v_est| [m/s]
  // Classification (monoslambot; zero otherwise).
  int candidates = 0;              ///< features being classified after the frame
  int decided_static = 0, decided_moving = 0, given_up = 0;  ///< classifications ended in the frame
  int retested = 0;                ///< map features taken out of the map (re-test; oracle: now moving)
};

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
  const slam::MonoSlamBot* filter = nullptr;                  ///< after the frame (map, trackers, classifier)
  int targets = 0;                                            ///< ids below are the known target's
};

struct RunResult {
  std::uint64_t run = 0;
  bool camera_estimated = true;  ///< false for estimator type `bot` (the camera is known)
  bool gauge_fixed = false;      ///< a known target fixes frame and scale
  bool diverged = false;
  int diverged_frame = -1;
  std::string divergence;        ///< the filter's reason
  std::vector<FrameMetrics> frames;
  std::vector<slam::SE3> truth;                         ///< true T_wc per frame
  std::vector<slam::CameraEstimate> estimate;           ///< per frame until divergence
  std::vector<slam::LandmarkEstimate> final_landmarks;  ///< the map at the end
  std::vector<Eigen::Vector3d> final_landmark_truth;    ///< true position of each (moving: at the end)
  std::vector<int> final_landmark_object;               ///< -1 static, else object index
  std::vector<double> final_landmark_speed;             ///< true speed of each at the end [m/s]
  std::vector<TrackerTrace> watched;  ///< per frame, when RunOptions::watch_feature >= 0
  bool classified = false;       ///< estimator type `monoslambot`: `classification` is filled
  std::vector<ClassifiedFeature> classification;  ///< every classification record, with its truth
  double seconds = 0.0;          ///< filter time (predict + update) of the whole run [s]; not deterministic
  bool image = false;            ///< sensor type `image`: the image_* members are filled
  std::vector<ImageMeasurementRecord> image_measurements;  ///< every front-end measurement
  std::vector<ImageTrackRecord> image_tracks;              ///< every track, by id
  double render_seconds = 0.0, frontend_seconds = 0.0;     ///< image mode [s]; not deterministic
};

struct RunOptions {
  std::uint64_t run = 0;                        ///< run index of the random streams
  std::function<void(int, int)> progress;       ///< (frames done, total), may be empty
  int watch_feature = -1;                       ///< feature id whose tracker is traced per frame (-1: none)
  std::function<void(const ImageFrameView&)> on_image_frame;  ///< image mode: called after each frame, may be empty
};

/// The true world position and velocity of feature `id` at the current frame of `world`
/// ([p_w ; v_w]; a static point has zero velocity). False when id is not a feature of the
/// world (the projection sensor's ids; image features: ImageSensor::featureState).
bool featureTruth(const World& world, int id, slam::Vec6* y);

/// Simulate and estimate one run of the scenario.
RunResult runEstimator(const Scenario& scenario, const RunOptions& options);

/// The run's figures for summary.json (deterministic: no timing).
nlohmann::json runSummary(const Scenario& scenario, const RunResult& r);

/// Write the run's files into `dir` (complete or not at all). timing.json holds the only
/// non-deterministic figures.
void writeRunDirectory(const Scenario& scenario, const RunResult& r, const std::string& dir, bool overwrite);

/// metrics.csv columns, in order (also read back by the Monte Carlo aggregation).
const std::vector<std::string>& metricsColumns();

}  // namespace sim
