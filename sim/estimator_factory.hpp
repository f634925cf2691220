#pragma once
// The one place that turns a scenario's estimator section into an estimator: the only switch
// on the estimator type in slambot. Type-implied settings are resolved here, and every use of
// the truth by an estimator is a named truth hook that summary.json lists:
//   initial_state   the prior of the camera (and the known target's points) is drawn around
//                   the truth, so that the truth is a sample of it (every SLAM type)
//   labels          moving/static labels of the features from the truth (`oracle`, `bot`)
//   tracker_priors  trackers' prior means drawn around the truth (`init: truth_sampled`)
//   known_camera    the true camera pose as a KnownPose event before each frame (`bot`,
//                   `ego_motion: known_camera`)
//   ideal_linearisation  the planar `ideal_ekf` takes its Jacobians at the true robot pose
//                   and landmarks (the consistency reference; docs/planar-slam.md)
// A planar robot's filters start at its true first pose with zero covariance (`initial_state`:
// that pose defines the world frame).
// To add an estimator: its folder in slam/, one case below, its scenario keys
// (docs/architecture.md).

#include <cstdint>
#include <memory>
#include <functional>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "sim/truth/truth_source.hpp"
#include "slam/estimator/estimator.hpp"
#include "slam/frontend/active_search.hpp"
#include "slam/localmaps/local_maps_estimator.hpp"
#include "slam/planar/planar_estimator.hpp"

namespace sim {

struct EstimatorSetup {
  std::unique_ptr<slam::Estimator> estimator;
  /// Image mode: the front-end stage in front of the estimator (owned by `estimator`).
  slam::ActiveSearchEstimator* image_stage = nullptr;
  /// The run loop gives the estimator the true camera pose (KnownPose) before each frame.
  bool known_pose = false;
  bool estimates_camera = false;          ///< the estimator estimates the camera
  std::vector<std::string> truth_hooks;   ///< the named uses of the truth, in the order above
  /// What fixes the estimate's frame and scale when not a known target (summary.json
  /// "gauge"; empty: the known-target rule).
  std::string gauge;
  /// estimator.local_maps: the local-map filter inside `estimator` (behind the image stage in
  /// image mode), whose global map the run loop scores at the end; null otherwise.
  const slam::LocalMapsEstimator* local_maps = nullptr;
  /// Planar EKF-SLAM with estimator.association other than known: what the association has
  /// done so far (summary.json "association"); empty otherwise.
  std::function<slam::AssociationCounts()> association;
};

/// The estimator section with every setting its type implies filled in; the only place the
/// type implies settings (a Scenario built in C++ behaves as the same one loaded from a file):
/// trackers on for `bot`, `monoslambot` and `oracle`, off for `monoslam`; the known camera for
/// `bot`, the SLAM camera otherwise; MonoSLAMBOT's re-test watch over 8 frames.
EstimatorConfig resolveEstimatorConfig(const EstimatorConfig& config);

/// Build the scenario's estimator for run `run` (its random streams "filter_init" and
/// "tracker_init"), with `truth` at the run's first frame; the hooks keep a reference to
/// `truth`, which must outlive the estimator. Throws std::invalid_argument for a combination
/// the estimator cannot run (e.g. `bot` on images).
EstimatorSetup makeEstimator(const Scenario& scenario, const TruthSource& truth, std::uint64_t run);

}  // namespace sim
