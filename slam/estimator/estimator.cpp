#include "slam/estimator/estimator.hpp"

#include <chrono>

namespace slam {

const char* sensorKindName(SensorKind k) {
  switch (k) {
    case SensorKind::Camera: return "camera";
    case SensorKind::Image: return "image";
    case SensorKind::Stereo: return "stereo";
    case SensorKind::Imu: return "imu";
    case SensorKind::RangeBearing: return "range_bearing";
    case SensorKind::KnownPose: return "known_pose";
    case SensorKind::BodyVelocity: return "body_velocity";
    case SensorKind::SpeedSteer: return "speed_steer";
  }
  return "?";
}

std::vector<MeasurementPrediction> Estimator::predictMeasurements(double t, double /*pixel_sigma*/) {
  advance(t);
  return {};
}
bool Estimator::discarded(int /*id*/) const { return false; }
FeatureRole Estimator::role(int /*id*/) const { return FeatureRole::Unknown; }
std::optional<CameraEstimate> Estimator::camera() const { return std::nullopt; }
std::vector<LandmarkEstimate> Estimator::landmarks() const { return {}; }
std::optional<PlanarPoseEstimate> Estimator::planarPose() const { return std::nullopt; }
std::vector<PlanarLandmarkEstimate> Estimator::planarLandmarks() const { return {}; }
bool Estimator::tracksMovingFeatures() const { return false; }
std::vector<TrackerEstimate> Estimator::trackers() const { return {}; }
const EgoMotion* Estimator::lastEgoMotion() const { return nullptr; }
bool Estimator::classifies() const { return false; }
const ClassificationRecord* Estimator::classification(int /*id*/) const { return nullptr; }
std::vector<ClassificationRecord> Estimator::classifications() const { return {}; }
EstimatorFrameReport Estimator::frameReport() const { return {}; }

void addMapReport(const FrameReport& s, EstimatorFrameReport* r) {
  r->predicted_visible = s.predicted_visible;
  r->measured = s.measured;
  r->matched = s.matched;
  r->gated = s.gated;
  r->landmarks = s.landmarks;
  r->added = s.added;
  r->deleted = s.deleted;
  r->switched = s.switched;
  r->nis = s.nis;
  r->nis_dof = s.nis_dof;
  r->init = s.init;
}

void addTrackerReport(const TrackerBankReport& b, EstimatorFrameReport* r) {
  r->trackers = b.trackers;
  r->tracker_created = b.created;
  r->tracker_deleted = b.deleted;
  r->tracker_updated = b.updated;
  r->tracker_gated = b.gated;
}

namespace {
long long nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

ScopedTimer::ScopedTimer(double* seconds) : seconds_(seconds), start_ns_(nowNs()) {}
ScopedTimer::~ScopedTimer() { *seconds_ += 1e-9 * static_cast<double>(nowNs() - start_ns_); }

}  // namespace slam
