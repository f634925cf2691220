#include "sim/simulate_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>

#include "sim/eval/trajectory.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "sim/utf8.hpp"
#include "slam/geometry/quaternion.hpp"

#include "slambot_version.inc"  // generated at build time: #define SLAMBOT_VERSION "..."

namespace sim {

std::string versionString() { return SLAMBOT_VERSION; }

nlohmann::json nanToNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }


nlohmann::json simulateToDirectory(const Scenario& scenario, const SimulateOptions& options) {
  StagedDirectory dir(options.out_dir, options.overwrite);
  Simulation sim(scenario, options.run);

  TextFile cam(dir.file("truth_cam.tum"));
  cam.line("# t tx ty tz qx qy qz qw  (T_wc: camera to world; TUM format)");
  TextFile rates(dir.file("truth_cam_rates.csv"));
  rates.line("frame,t,vx,vy,vz,ax,ay,az,wx,wy,wz,alpha_x,alpha_y,alpha_z");
  TextFile state(dir.file("truth_cam_state.csv"));
  state.line("frame,t,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz,vx,vy,vz,wx,wy,wz");
  TextFile points(dir.file("truth_points.csv"));
  points.line("id,object,frame,t,x,y,z");
  TextFile objects(dir.file("truth_objects.csv"));
  objects.line("frame,t,object,name,x,y,yaw,vx,vy,yaw_rate");
  TextFile meas(dir.file("measurements.csv"));
  meas.line("frame,t,id,u,v,sigma");
  TextFile mtruth(dir.file("measurement_truth.csv"));
  mtruth.line("frame,id,object,moving,outlier,u_true,v_true,depth");

  // IMU files only when the scenario has IMUs (docs/output-formats.md).
  std::optional<TextFile> imu, velocity, imu_truth, stereo;
  bool inertial = false, velocities = false;
  for (const ImuConfig& c : scenario.imus) (c.output == ImuConfig::Output::Velocity ? velocities : inertial) = true;
  if (inertial) {
    imu.emplace(dir.file("imu.csv"));
    imu->line("t,sensor,ax,ay,az,gx,gy,gz");
  }
  if (velocities) {
    velocity.emplace(dir.file("velocity.csv"));
    velocity->line("t,sensor,vx,vy,vz,wx,wy,wz");
  }
  if (scenario.sensor.stereo) {
    stereo.emplace(dir.file("stereo_measurements.csv"));
    stereo->line("frame,t,id,ul,vl,ur,vr,sigma");
  }
  if (!scenario.imus.empty()) {
    imu_truth.emplace(dir.file("imu_truth.csv"));
    imu_truth->line(
        "t,sensor,tx,ty,tz,qx,qy,qz,qw,vx,vy,vz,fx,fy,fz,wx,wy,wz,bax,bay,baz,bgx,bgy,bgz");
  }
  std::vector<long> imu_samples(scenario.imus.size(), 0);

  for (const StaticPoint& p : sim.world().staticPoints())
    points.printf("%d,-1,-1,nan,%.17g,%.17g,%.17g\n", p.id, p.p_w.x(), p.p_w.y(), p.p_w.z());

  long n_meas = 0, n_static = 0, n_moving = 0, n_outliers = 0;
  long n_dropped = 0, n_occluded = 0, n_out_image = 0, n_out_depth = 0;
  int min_per_frame = -1, max_per_frame = 0;
  const int total = sim.frameCount();
  while (!sim.done()) {
    const SimFrame& fr = sim.step();
    cam.printf("%s", eval::tumLine(fr.t, fr.camera.T_wc).c_str());
    const CameraState& c = fr.camera;
    rates.printf("%d,%.9f,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g\n", fr.index, fr.t,
                 c.v_w.x(), c.v_w.y(), c.v_w.z(), c.a_w.x(), c.a_w.y(), c.a_w.z(), c.omega_c.x(), c.omega_c.y(),
                 c.omega_c.z(), c.alpha_c.x(), c.alpha_c.y(), c.alpha_c.z());
    state.printf("%d,%.17g", fr.index, fr.t);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) state.printf(",%.17g", c.T_wc.R(i, j));
    state.printf(",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", c.T_wc.t.x(), c.T_wc.t.y(),
                 c.T_wc.t.z(), c.v_w.x(), c.v_w.y(), c.v_w.z(), c.omega_c.x(), c.omega_c.y(), c.omega_c.z());
    for (const render::ScenePoint& p : fr.moving_points)
      points.printf("%d,%d,%d,%.17g,%.17g,%.17g,%.17g\n", p.id, p.object, fr.index, fr.t, p.p_w.x(), p.p_w.y(),
                    p.p_w.z());
    for (std::size_t i = 0; i < fr.objects.size(); ++i) {
      const ObjectState& o = fr.objects[i];
      objects.printf("%d,%.17g,%zu,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", fr.index, fr.t, i,
                     scenario.world.objects[i].name.c_str(), o.p_w.x(), o.p_w.y(), o.yaw, o.v_w.x(), o.v_w.y(),
                     o.yaw_rate);
    }
    for (const ImuReading& r : fr.imu) {
      const slam::ImuSample& m = r.sample;
      if (r.velocity_output)
        velocity->printf("%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", m.t, r.sensor, r.velocity.v_b.x(),
                         r.velocity.v_b.y(), r.velocity.v_b.z(), r.velocity.w_b.x(), r.velocity.w_b.y(),
                         r.velocity.w_b.z());
      else
        imu->printf("%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", m.t, r.sensor, m.accel_b.x(), m.accel_b.y(),
                    m.accel_b.z(), m.gyro_b.x(), m.gyro_b.y(), m.gyro_b.z());
      const slam::Vec4 q = slam::rotationToQuat(r.T_wi.R);  // [w x y z]
      imu_truth->printf("%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", m.t, r.sensor, r.T_wi.t.x(),
                        r.T_wi.t.y(), r.T_wi.t.z(), q(1), q(2), q(3), q(0));
      for (const Eigen::Vector3d* v : {&r.v_wi, &r.ideal.f_i, &r.ideal.omega_i, &r.accel_bias, &r.gyro_bias})
        imu_truth->printf(",%.17g,%.17g,%.17g", v->x(), v->y(), v->z());
      imu_truth->line("");
      for (std::size_t i = 0; i < scenario.imus.size(); ++i) imu_samples[i] += scenario.imus[i].id == r.sensor ? 1 : 0;
    }
    const auto& feats = fr.measurements.features;
    for (std::size_t i = 0; i < feats.size(); ++i) {
      const slam::FeatureMeasurement& m = feats[i];
      const render::MeasurementTruth& mt = fr.truth.measurements[i];
      meas.printf("%d,%.17g,%d,%.17g,%.17g,%.17g\n", fr.index, fr.t, m.id, m.uv.x(), m.uv.y(), m.sigma);
      mtruth.printf("%d,%d,%d,%d,%d,%.9f,%.9f,%.12g\n", fr.index, mt.id, mt.object, mt.moving ? 1 : 0,
                    mt.outlier ? 1 : 0, mt.uv_true.x(), mt.uv_true.y(), mt.depth);
      ++n_meas;
      (mt.moving ? n_moving : n_static) += 1;
      n_outliers += mt.outlier ? 1 : 0;
    }
    if (fr.stereo)
      for (const slam::StereoFeature& f : fr.stereo->features)
        stereo->printf("%d,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g\n", fr.index, fr.t, f.id, f.z(0), f.z(1), f.z(2),
                       f.z(3), f.sigma);
    const int nf = static_cast<int>(feats.size());
    min_per_frame = min_per_frame < 0 ? nf : std::min(min_per_frame, nf);
    max_per_frame = std::max(max_per_frame, nf);
    n_dropped += fr.truth.dropped;
    n_occluded += fr.truth.occluded;
    n_out_image += fr.truth.out_of_image;
    n_out_depth += fr.truth.out_of_depth;
    if (options.progress) options.progress(fr.index + 1, total);
  }
  for (TextFile* f : {&cam, &rates, &state, &points, &objects, &meas, &mtruth}) f->close();
  for (std::optional<TextFile>* f : {&imu, &velocity, &imu_truth, &stereo})
    if (*f) (*f)->close();
  // The scenario as it ran (canonical text, --set overrides applied): `slambot replay` reads it.
  writeFileAtomic(dir.file("scenario.yaml"), scenario.canonical);

  nlohmann::json s;
  s["scenario"] = scenario.name;
  s["scenario_file"] = escapeInvalidUtf8(scenario.source_path);  // JSON needs UTF-8
  s["scenario_hash"] = scenarioHash(scenario);
  s["seed"] = scenario.seed;
  s["run"] = options.run;
  s["version"] = versionString();
  s["frames"] = total;
  s["frame_rate"] = scenario.camera.frame_rate;
  s["duration"] = scenario.duration;
  s["static_points"] = sim.world().staticPoints().size();
  s["moving_objects"] = scenario.world.objects.size();
  s["moving_points"] = sim.world().objectFeatures().size();
  s["measurements"] = {{"total", n_meas},
                       {"static", n_static},
                       {"moving", n_moving},
                       {"outliers", n_outliers},
                       {"per_frame_mean", total > 0 ? static_cast<double>(n_meas) / total : 0.0},
                       {"per_frame_min", std::max(min_per_frame, 0)},
                       {"per_frame_max", max_per_frame}};
  if (!scenario.imus.empty()) {
    s["imu"] = nlohmann::json::array();
    for (std::size_t i = 0; i < scenario.imus.size(); ++i)
      s["imu"].push_back({{"id", scenario.imus[i].id}, {"rate_hz", scenario.imus[i].rate_hz}, {"samples", imu_samples[i]}});
  }
  s["not_measured"] = {{"dropped", n_dropped},
                       {"occluded", n_occluded},
                       {"out_of_image", n_out_image},
                       {"out_of_depth", n_out_depth}};
  writeFileAtomic(dir.file("summary.json"), s.dump(2) + "\n");
  dir.commit();
  return s;
}

}  // namespace sim
