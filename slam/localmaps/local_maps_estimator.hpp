#pragma once
// MonoSLAM in bounded local maps (docs/localmaps.md): the camera is estimated in a local map
// whose frame is its base frame B_i (the camera pose when the map was opened: the camera
// starts at its origin with zero covariance), closed when its mapped features reach
// max_features; the next one opens at the camera pose then. The global level is either
// - joined (Tardos et al. 2002, Estrada et al. 2005 map joining): each closed map is
//   transformed into B_0 and appended to one global map of features and base frames, a
//   re-observed feature fused with its earlier estimate; or
// - base_frames: the global map is the chain of base frames with their covariance; the local
//   maps are kept, and when a full map is left the camera goes on in the map whose area it is
//   in (its base frame nearest), or in a new map.
// Map 0 is the run's MonoSLAM in the world frame (the known target fixes it), so B_0 = W.
// The per-frame cost is that of one local map; the global work happens once per closed map.

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "slam/estimator/estimator.hpp"
#include "slam/localmaps/global_map.hpp"
#include "slam/localmaps/local_maps_options.hpp"
#include "slam/monoslam/monoslam.hpp"

namespace slam {

/// One local map as it ends up (or is now): its base frame and its features in that frame.
struct LocalMapRecord {
  int index = 0;       ///< local map i, on base frame `base`
  int base = 0;        ///< its base frame's index in the global map
  int opened_frame = 0, closed_frame = -1;  ///< -1: still open
  int reopened = 0;    ///< times the camera came back to it (base_frames)
  LocalMapSummary summary;  ///< features in B (converged ones) with their joint covariance, last camera pose
};

/// A base frame or feature of the global map with the estimate in the global frame.
struct GlobalMapEstimate {
  std::vector<GlobalBaseFrame> base_frames;
  /// joined: the global map's features; base_frames: each local map's converged features
  /// carried into B_0 through their base frame (a feature seen in two maps appears twice).
  std::vector<GlobalFeature> features;
};

class LocalMapsEstimator : public Estimator {
 public:
  LocalMapsEstimator(const Pinhole& cam, const LocalMapsOptions& options, const MonoSlam::InitialCamera& init);

  /// A known-target point (map 0, world frame).
  void addKnownLandmark(int id, const Eigen::Vector3d& p_w, const Eigen::Matrix3d& P);

  std::string name() const override { return "monoslam"; }
  void advance(double t) override;
  bool process(const SensorEvent& event) override;
  /// The current local map's predictions (pixels do not depend on the map's frame).
  std::vector<MeasurementPrediction> predictMeasurements(double t, double pixel_sigma) override;
  FeatureRole role(int id) const override;
  bool discarded(int id) const override;
  std::optional<CameraEstimate> camera() const override;
  /// The current local map's features in the global frame (their base frame's uncertainty
  /// included): what the camera is matched against now.
  std::vector<LandmarkEstimate> landmarks() const override;
  EstimatorFrameReport frameReport() const override;
  EstimatorHealth health() const override;

  const LocalMapsOptions& options() const { return options_; }
  int localMapCount() const { return static_cast<int>(maps_.size()); }
  int currentMap() const { return current_; }
  /// Features in the current local map.
  int currentFeatures() const { return maps_[static_cast<std::size_t>(current_)].filter->report().landmarks; }
  const GlobalMap& globalMap() const { return global_; }
  /// The global map now (features and base frames with covariance).
  GlobalMapEstimate globalMapEstimate() const;
  /// Every local map: closed ones as closed (joined) or as they are now (base_frames), the
  /// open one as it is now.
  std::vector<LocalMapRecord> localMaps() const;
  /// Seconds spent in the global level (closing, joining, relocating); not deterministic.
  double globalSeconds() const { return global_seconds_; }

 private:
  struct Map {
    std::unique_ptr<MonoSlam> filter;  // kept for base_frames; released after joining
    LocalMapRecord record;
    double radius = -1.0;  // base_frames: camera distance from `start_g` when it was first closed
    Vec3 start_g = Vec3::Zero();  // the camera's global position when the map was opened (B_i's; map 0: the first camera's)
  };
  MonoSlamOptions localOptions() const;
  SE3 baseOf(int map) const { return global_.baseFramePose(maps_[static_cast<std::size_t>(map)].record.base); }
  /// After a frame: close the current map if full and move the camera on.
  void maybeClose(int frame, double t);
  void openMap(int base, int frame, double t, const Vec13& x, const Mat13& P);

  Pinhole cam_;
  LocalMapsOptions options_;
  GlobalMap global_;
  std::vector<Map> maps_;
  int current_ = 0;
  std::set<int> known_;
  JoinReport last_join_;
  FeatureInitCounts released_init_;  // feature_init counters of the maps released after joining
  int last_frame_ = 0;  // index of the last frame processed
  double global_seconds_ = 0.0;
};

}  // namespace slam
