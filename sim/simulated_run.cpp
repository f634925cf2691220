#include "sim/simulated_run.hpp"

#include "sim/estimation_run.hpp"

namespace sim {

SimulatedRun::SimulatedRun(const Scenario& scenario, std::uint64_t run) : sim_(scenario, run) {
  ids_ = featureIdsOf(sim_.world());
  scenario_mask_true_camera_ = scenario.sensor.movingMaskOn() && scenario.sensor.mask_true_camera;
  scenario_mask_depth_ =
      scenario.sensor.movingMaskOn() && scenario.sensor.moving_mask.compensation == slam::detection::Compensation::kDepth;
  if (scenario.sensor.type == SensorConfig::Type::Image) image_ = std::make_unique<ImageSensor>(scenario, sim_.world());
}

const std::vector<slam::SensorEvent>& SimulatedRun::next() {
  frame_ = &sim_.step();
  events_.clear();
  for (const ImuReading& r : frame_->imu) {
    if (r.velocity_output)
      events_.push_back(slam::SensorEvent{r.sample.t, r.sensor, r.velocity});
    else
      events_.push_back(slam::SensorEvent{r.sample.t, r.sensor, r.sample});
  }
  const int camera = frame_->measurements.sensor;
  if (image_) {
    // The known target stays a projected fiducial; everything else comes from the image.
    fiducials_.clear();
    for (const slam::FeatureMeasurement& m : frame_->measurements.features)
      if (ids_.kind(m.id) == FeatureIdLayout::Kind::Target) fiducials_.push_back(m);
    slam::ImageFrame im;
    im.index = frame_->index;
    im.t = frame_->t;
    im.image = &image_->render(sim_.world(), frame_->camera.T_wc);
    im.fiducials = &fiducials_;
    if (scenario_mask_true_camera_) im.mask_pose = &frame_->camera.T_wc;
    if (scenario_mask_depth_) im.mask_depth = &image_->image().depth_m;
    events_.push_back(slam::SensorEvent{frame_->t, camera, im});
  } else {
    events_.push_back(slam::SensorEvent{frame_->t, camera, frame_->measurements});
    if (frame_->stereo) events_.push_back(slam::SensorEvent{frame_->t, camera, *frame_->stereo});
  }
  return events_;
}

bool SimulatedRun::feature(int id, Eigen::Matrix<double, 6, 1>* y, int* object) const {
  *object = -1;
  if (ids_.kind(id) == FeatureIdLayout::Kind::ImageTrack)
    return image_ && image_->featureState(sim_.world(), id, y, object);
  if (!featureTruth(sim_.world(), id, y)) return false;
  if (ids_.kind(id) == FeatureIdLayout::Kind::ObjectFeature)
    *object = sim_.world().objectFeatures()[static_cast<std::size_t>(ids_.index(id))].object;
  return true;
}

Eigen::Vector3d SimulatedRun::staticPoint(int i) const {
  return sim_.world().staticPoints()[static_cast<std::size_t>(i)].p_w;
}

}  // namespace sim
