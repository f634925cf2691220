#pragma once
// Bearing-only tracking on a known camera behind the estimator interface (estimator type
// `bot`): the camera's pose comes as a KnownPose event before each camera frame, the
// trackers are predicted through the ego-motion between consecutive known poses, and the
// measurements of moving features (chosen by a labels function: the simulator's truth, or a
// detector's) update them. No SLAM, no camera estimate. docs/bot.md.

#include <functional>
#include <optional>

#include "slam/estimator/estimator.hpp"

namespace slam {

class KnownCameraTrackers : public Estimator {
 public:
  /// moving(id): true for the features to track (the others are ignored).
  using Labels = std::function<bool(int id)>;

  /// `health`: the windowed innovation tests over the trackers' fused measurements (NIS of all
  /// trackers of a frame together, 2 dof per measurement; the share the gates rejected).
  KnownCameraTrackers(const Pinhole& cam, const TrackerBankOptions& options, Labels moving,
                      const InnovationHealthOptions& health = {});

  TrackerBank& bank() { return bank_; }

  std::string name() const override { return "bot"; }
  void advance(double t) override;
  bool process(const SensorEvent& event) override;
  FeatureRole role(int id) const override;
  bool discarded(int id) const override { return !bank_.tracker(id) && bank_.retired(id); }
  bool tracksMovingFeatures() const override { return true; }
  std::vector<TrackerEstimate> trackers() const override;
  const EgoMotion* lastEgoMotion() const override { return &ego_; }
  EstimatorFrameReport frameReport() const override;
  EstimatorHealth health() const override { return {false, "", innovation_health_.report()}; }

 private:
  TrackerBank bank_;
  Labels moving_;
  std::optional<SE3> pose_;       // known pose of the next frame
  std::optional<SE3> last_pose_;  // of the previous frame
  double last_t_ = 0.0;
  EgoMotion ego_;
  Frame moving_in_;
  InnovationHealthMonitor innovation_health_;
};

}  // namespace slam
