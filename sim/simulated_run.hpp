#pragma once
// sim::SimulatedRun: the live simulation as a run source: each frame the world steps, the
// projection sensor measures, and in image mode the frame is rendered and given as an image
// event with the known target's projections as fiducials. Its truth is the world's.

#include <memory>

#include "sim/image_sensor.hpp"
#include "sim/run_source.hpp"
#include "sim/simulation.hpp"

namespace sim {

class SimulatedRun : public RunSource {
 public:
  /// Throws std::runtime_error when the image mode cannot render (no OSMesa).
  SimulatedRun(const Scenario& scenario, std::uint64_t run);

  const Simulation& simulation() const { return sim_; }
  /// The current frame with its truth (which measurements are outliers, ...).
  const SimFrame& frame() const { return *frame_; }

  int frameCount() const override { return sim_.frameCount(); }
  bool done() const override { return sim_.done(); }
  const std::vector<slam::SensorEvent>& next() override;
  int frameIndex() const override { return frame_->index; }
  double frameTime() const override { return frame_->t; }
  const slam::Frame& measurements() const override { return frame_->measurements; }
  ImageSensor* imageSensor() override { return image_.get(); }
  const World* world() const override { return &sim_.world(); }

  const FeatureIdLayout& ids() const override { return ids_; }
  const CameraState& camera() const override { return frame_->camera; }
  bool feature(int id, Eigen::Matrix<double, 6, 1>* y, int* object) const override;
  Eigen::Vector3d staticPoint(int i) const override;

 private:
  Simulation sim_;
  std::unique_ptr<ImageSensor> image_;
  FeatureIdLayout ids_;
  const SimFrame* frame_ = nullptr;
  std::vector<slam::SensorEvent> events_;
  std::vector<slam::FeatureMeasurement> fiducials_;
  bool scenario_mask_true_camera_ = false;  // the mask compensates with the true camera pose
  bool scenario_mask_depth_ = false;        // ... through the rendered depth
};

}  // namespace sim
