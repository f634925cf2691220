#include "sim/simulation.hpp"

#include <algorithm>
#include <cassert>
#include <unordered_map>

namespace sim {

render::ProjectionOptions projectionOptions(const SensorConfig& s) {
  render::ProjectionOptions o;
  o.margin = s.margin;
  o.min_depth = s.min_depth;
  o.max_depth = s.max_depth;
  o.occlusion = s.occlusion;
  o.pixel_sigma = s.pixel_sigma;
  o.dropout = s.dropout;
  o.outlier_rate = s.outlier_rate;
  o.outlier_radius = s.outlier_radius;
  return o;
}

Simulation::Simulation(const Scenario& scenario, std::uint64_t run)
    : scenario_(scenario),
      run_(run),
      sensor_(projectionOptions(scenario.sensor)),
      jitter_rng_(scenario.seed, run, "jitter"),
      noise_rng_(scenario.seed, run, "noise"),
      dropout_rng_(scenario.seed, run, "dropout"),
      outlier_rng_(scenario.seed, run, "outliers"),
      stereo_rng_(scenario.seed, run, "stereo/noise") {
  world_ = std::make_unique<World>(scenario_, run_);
  const TrajectoryConfig& tc = scenario_.camera.trajectory;
  if (tc.type == TrajectoryConfig::Type::Body) {
    for (std::size_t i = 0; i < scenario_.world.objects.size(); ++i)
      if (scenario_.world.objects[i].name == tc.body) body_index_ = static_cast<int>(i);
    assert(body_index_ >= 0 && "the loader checks that trajectory.body names an object");
  } else {
    base_ = makeBaseTrajectory(tc);
  }
  frame_count_ = scenario_.frameCount();
  // Either perturbation draws from the "jitter" stream; a hand-shake scene draws exactly what
  // it drew before the process model existed.
  if (scenario_.camera.jitter.type == JitterConfig::Type::ProcessModel)
    process_motion_ = std::make_unique<ProcessModelMotion>(scenario_.camera.jitter, scenario_.camera.frame_rate,
                                                           frame_count_, jitter_rng_);
  else
    jitter_ = std::make_unique<HandShake>(scenario_.camera.jitter, jitter_rng_);
  for (const ImuConfig& imu : scenario_.imus) {
    assert(base_ && "the loader refuses IMUs on a body-mounted camera");
    assert(!process_motion_ && "the loader refuses IMUs on the process-model motion");
    imus_.emplace_back(imu, scenario_.seed, run_);
  }
}

CameraState Simulation::cameraAt(double t) const {
  CameraState base;
  if (base_) {
    base = base_->at(t);
  } else {
    const TrajectoryConfig& tc = scenario_.camera.trajectory;
    const ObjectState& o = world_->objects()[static_cast<std::size_t>(body_index_)];
    base = cameraOnBody(t, o.p_w, o.yaw, o.v_w, o.yaw_rate, o.a_w, o.yaw_acc, tc.mount_offset, tc.mount_pitch);
  }
  if (process_motion_) return applyProcessMotion(base, process_motion_->at(t));
  return applyJitter(base, jitter_->at(t));
}

void Simulation::measureStereo(const render::Scene& scene) {
  const SensorConfig::Stereo& st = *scenario_.sensor.stereo;
  const slam::Pinhole& cam = scenario_.camera.intrinsics;
  render::Scene right = scene;
  right.T_wc.t = scene.T_wc.t + scene.T_wc.R * Eigen::Vector3d(st.baseline, 0.0, 0.0);
  std::unordered_map<int, const render::ScenePoint*> by_id;
  for (const render::ScenePoint& p : scene.points) by_id[p.id] = &p;
  slam::StereoFrame f;
  f.index = current_.index;
  f.t = current_.t;
  const slam::Frame& left = current_.measurements;
  for (std::size_t i = 0; i < left.features.size(); ++i) {
    const slam::FeatureMeasurement& m = left.features[i];
    const render::MeasurementTruth& mt = current_.truth.measurements[i];
    // Four draws per left measurement, seen on the right or not: a point's noise does not
    // depend on which other points are visible.
    const double n_u = stereo_rng_.normal(), n_v = stereo_rng_.normal();
    const double o_u = stereo_rng_.uniform(0.0, cam.width), o_v = stereo_rng_.uniform(0.0, cam.height);
    const auto it = by_id.find(m.id);
    if (it == by_id.end()) continue;
    Eigen::Vector2d uv_r;
    if (sensor_.visibility(right, it->second->p_w, &uv_r) != render::Visibility::Measured) continue;
    if (!(mt.uv_true.x() - uv_r.x() >= st.min_disparity)) continue;
    slam::StereoFeature sf;
    sf.id = m.id;
    sf.sigma = m.sigma;
    sf.z.head<2>() = m.uv;
    sf.z.tail<2>() = mt.outlier ? Eigen::Vector2d(o_u, o_v) : Eigen::Vector2d(uv_r.x() + m.sigma * n_u, uv_r.y() + m.sigma * n_v);
    f.features.push_back(sf);
    StereoTruth tr;
    tr.id = m.id;
    tr.z_true << mt.uv_true, uv_r;
    tr.outlier = mt.outlier;
    current_.stereo_truth.push_back(tr);
  }
  current_.stereo = std::move(f);
}

const SimFrame& Simulation::step() {
  assert(!done());
  if (next_ > 0) world_->advanceFrame();
  const double t = world_->time();
  current_ = SimFrame{};
  current_.index = next_;
  current_.t = t;
  current_.camera = cameraAt(t);
  const render::Scene scene = world_->scene(scenario_.camera.intrinsics, current_.camera.T_wc);
  current_.measurements =
      sensor_.measure(scene, {&noise_rng_, &dropout_rng_, &outlier_rng_}, &current_.truth);
  current_.measurements.index = next_;
  current_.measurements.sensor = scenario_.sensor.id;
  if (scenario_.sensor.stereo) measureStereo(scene);
  for (ImuSensor& imu : imus_)
    while (imu.nextTime() <= t) current_.imu.push_back(imu.sample(cameraAt(imu.nextTime())));
  // One IMU's samples are in time order already; several are merged, ties in IMU order.
  if (imus_.size() > 1)
    std::stable_sort(current_.imu.begin(), current_.imu.end(),
                     [](const ImuReading& a, const ImuReading& b) { return a.sample.t < b.sample.t; });
  for (const render::ScenePoint& p : scene.points)
    if (p.object >= 0) current_.moving_points.push_back(p);
  current_.objects = world_->objects();
  ++next_;
  return current_;
}

}  // namespace sim
