#include "slam/bot/known_camera_trackers.hpp"

#include <stdexcept>

namespace slam {

KnownCameraTrackers::KnownCameraTrackers(const Pinhole& cam, const TrackerBankOptions& options, Labels moving,
                                         const InnovationHealthOptions& health)
    : bank_(cam, options), moving_(std::move(moving)), innovation_health_(health) {}

void KnownCameraTrackers::advance(double /*t*/) {
  // The trackers move with the camera's ego-motion, known only at the next pose.
}

bool KnownCameraTrackers::process(const SensorEvent& event) {
  if (const auto* pose = std::get_if<KnownPose>(&event.data)) {
    pose_ = pose->T_wc;
    return true;
  }
  const auto* frame = std::get_if<Frame>(&event.data);
  if (!frame) return false;
  if (!pose_) throw std::logic_error("KnownCameraTrackers: a camera frame without a KnownPose event before it");
  moving_in_.sensor = frame->sensor;
  moving_in_.index = frame->index;
  moving_in_.t = frame->t;
  moving_in_.features.clear();
  for (const FeatureMeasurement& m : frame->features)
    if (moving_(m.id)) moving_in_.features.push_back(m);
  ScopedTimer timer(&seconds_);
  if (last_pose_) {
    ego_ = egoMotionBetween(*last_pose_, *pose_, frame->t - last_t_);
    bank_.predict(ego_);
  }
  bank_.update(moving_in_, *pose_);
  const TrackerBankReport& rep = bank_.report();
  innovation_health_.addFrame(frame->index, rep.nis_sum, 2 * rep.updated, rep.updated + rep.gated, rep.gated);
  last_pose_ = pose_;
  last_t_ = frame->t;
  return true;
}

FeatureRole KnownCameraTrackers::role(int id) const {
  return bank_.tracker(id) ? FeatureRole::Tracked : FeatureRole::Unknown;
}

std::vector<TrackerEstimate> KnownCameraTrackers::trackers() const {
  return last_pose_ ? bank_.estimates(*last_pose_, nullptr) : std::vector<TrackerEstimate>{};
}

EstimatorFrameReport KnownCameraTrackers::frameReport() const {
  EstimatorFrameReport r;
  addTrackerReport(bank_.report(), &r);
  return r;
}

}  // namespace slam
