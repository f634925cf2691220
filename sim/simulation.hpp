#pragma once
// sim::Simulation: the run loop of one scenario run without an estimator: world physics,
// camera truth (base trajectory composed with hand-shake or process-model motion), scene snapshot and sensor.
// Each step yields the camera's measurements and, apart from them, the truth.

#include <memory>
#include <optional>
#include <vector>

#include "render/projection_sensor.hpp"
#include "sim/imu_sensor.hpp"
#include "sim/jitter.hpp"
#include "sim/process_motion.hpp"
#include "sim/scenario.hpp"
#include "sim/trajectory.hpp"
#include "sim/world.hpp"
#include "slam/core/frame.hpp"

namespace sim {

/// Everything about one frame: what the estimator may see (`measurements`) and the truth.
/// Truth of one stereo observation.
struct StereoTruth {
  int id = -1;
  Eigen::Vector4d z_true = Eigen::Vector4d::Zero();  ///< noise-free [uL vL uR vR] [px]
  bool outlier = false;                              ///< the left pixel is an outlier (the right one too)
};

struct SimFrame {
  int index = 0;
  double t = 0.0;
  CameraState camera;                  ///< true camera pose and rates
  slam::Frame measurements;            ///< the sensor's output
  render::FrameTruth truth;            ///< parallel to measurements.features
  std::vector<render::ScenePoint> moving_points;  ///< object features at their current world positions
  std::vector<ObjectState> objects;    ///< moving objects' planar states
  /// The IMU samples since the previous frame, t in (t_prev, t] (frame 0: t = 0), in time
  /// order, samples of equal time in the order of the scenario's IMUs.
  std::vector<ImuReading> imu;
  /// With SensorConfig::stereo: the left camera's measurements (`measurements`, the same
  /// pixels) with their right-image pixels, for the points the right camera sees too; truth
  /// parallel to stereo->features.
  std::optional<slam::StereoFrame> stereo;
  std::vector<StereoTruth> stereo_truth;
};

class Simulation {
 public:
  /// `run` selects the random streams (Monte Carlo run index); the scenario's seed is the base.
  Simulation(const Scenario& scenario, std::uint64_t run = 0);

  int frameCount() const { return frame_count_; }
  /// Index of the frame the next call to step() returns.
  int nextIndex() const { return next_; }
  bool done() const { return next_ >= frame_count_; }
  /// Produce the next frame (frame 0 at t = 0 first). Precondition: !done().
  const SimFrame& step();

  const Scenario& scenario() const { return scenario_; }
  const World& world() const { return *world_; }
  const render::ProjectionSensor& sensor() const { return sensor_; }

  /// True camera state at time t (base trajectory composed with jitter); for body-mounted
  /// cameras only at the current frame's time (the loader refuses IMUs on them).
  CameraState cameraAt(double t) const;

 private:
  void measureStereo(const render::Scene& scene);

  Scenario scenario_;
  std::uint64_t run_;
  std::unique_ptr<World> world_;
  std::unique_ptr<Trajectory> base_;
  std::unique_ptr<HandShake> jitter_;                 // camera.jitter type sinusoids
  std::unique_ptr<ProcessModelMotion> process_motion_;  // camera.jitter type process_model
  int body_index_ = -1;
  render::ProjectionSensor sensor_;
  std::vector<ImuSensor> imus_;
  slam::Rng jitter_rng_, noise_rng_, dropout_rng_, outlier_rng_;
  slam::Rng stereo_rng_;  // "stereo/noise": the right pixels' noise and outliers
  int frame_count_ = 0;
  int next_ = 0;
  SimFrame current_;
};

/// Sensor options from the scenario's sensor section.
render::ProjectionOptions projectionOptions(const SensorConfig& s);

}  // namespace sim
