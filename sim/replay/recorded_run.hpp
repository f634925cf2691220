#pragma once
// sim::RecordedRun: a folder that `slambot simulate` wrote (or anyone wrote in its layout,
// docs/replay.md) as a run source for `slambot replay`: the camera frames of measurements.csv
// as events, and the truth of truth_cam_state.csv (or truth_cam.tum), truth_points.csv and
// truth_objects.csv. No World, no Box2D, no renderer. Every number is read at the precision it
// was written with; simulate writes them to round-trip exactly, so a replay of its folder
// gives the bytes of `slambot run`.

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/run_source.hpp"
#include "sim/scenario.hpp"

namespace sim {

/// A malformed or missing file of a recorded folder; the message starts with "path:line:".
struct RecordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class RecordedRun : public RunSource {
 public:
  /// Read the folder. `targets`: how many of the first static points are the known target
  /// (the scenario's); `camera`: the camera's sensor id. Throws RecordError naming the file,
  /// line and column of a problem.
  RecordedRun(const std::string& folder, int targets, int camera = 0);

  /// IMU samples read from imu.csv (0 without the file).
  long imuSamples() const { return imu_samples_; }

  /// True if the folder has the truth of the camera (then everything can be scored).
  bool hasTruth() const { return has_truth_; }

  int frameCount() const override { return static_cast<int>(frames_.size()); }
  bool done() const override { return next_ >= frames_.size(); }
  const std::vector<slam::SensorEvent>& next() override;
  int frameIndex() const override { return frames_[cur_].frame.index; }
  double frameTime() const override { return frames_[cur_].frame.t; }
  const slam::Frame& measurements() const override { return frames_[cur_].frame; }

  const FeatureIdLayout& ids() const override { return ids_; }
  const CameraState& camera() const override { return frames_[cur_].camera; }
  bool feature(int id, Eigen::Matrix<double, 6, 1>* y, int* object) const override;
  Eigen::Vector3d staticPoint(int i) const override { return statics_[static_cast<std::size_t>(i)]; }

 private:
  struct MovingPoint {
    int object = -1;
    Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  };
  struct ObjectTruth {
    Eigen::Vector2d p_w = Eigen::Vector2d::Zero(), v_w = Eigen::Vector2d::Zero();
    double yaw_rate = 0.0;
  };
  struct RecordedImu {
    int sensor = 0;
    bool velocity = false;     // from velocity.csv: `body` is the event
    slam::ImuSample sample;    // from imu.csv (t also for velocity samples)
    slam::BodyVelocity body;
  };
  struct RecordedFrame {
    slam::Frame frame;
    std::vector<RecordedImu> imu;        // samples in (previous frame's t, t], in time order (ties: imu.csv first)
    std::optional<slam::StereoFrame> stereo;  // stereo_measurements.csv
    CameraState camera;
    std::map<int, MovingPoint> moving;   // object features by id
    std::vector<ObjectTruth> objects;    // by object index
  };
  std::vector<RecordedFrame> frames_;
  std::vector<Eigen::Vector3d> statics_;
  FeatureIdLayout ids_;
  bool has_truth_ = false;
  long imu_samples_ = 0;
  std::size_t next_ = 0, cur_ = 0;
  std::vector<slam::SensorEvent> events_;
};

}  // namespace sim
