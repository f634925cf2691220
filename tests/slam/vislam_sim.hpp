// A small simulated world for the visual-inertial EKF tests: a body that drives loops on
// constant-twist segments (so T_{k+1} = T_k exp(dt u^) is its exact truth), landmarks on rings
// around the loop, noisy body velocities at 100 Hz and noisy stereo pixels at 10 Hz, and the
// filter run on them with the pose NEES of every frame.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "slam/estimator/sensor_event.hpp"
#include "slam/util/rng.hpp"
#include "slam/vislam/vislam_ekf.hpp"

namespace slam_test {

struct VislamSim {
  int frames = 300;             ///< stereo frames (10 Hz)
  int steps_per_frame = 10;     ///< velocity samples per frame
  double dt = 0.01;             ///< velocity sample interval [s]
  double sigma_px = 1.0;        ///< pixel noise sd [px]
  double sigma_v = 0.3;         ///< linear velocity noise sd per axis and sample [m/s]
  double sigma_w = 0.05;        ///< angular velocity noise sd per axis and sample [rad/s]
  int landmarks = 120;
  double max_depth = 40.0;      ///< the sensor sees points closer than this [m]

  slam::StereoRig rig() const {
    slam::StereoRig r;
    r.fx = r.fy = 500.0;
    r.cx = 320.0;
    r.cy = 240.0;
    r.b = 0.5;
    r.width = 640;
    r.height = 480;
    slam::Mat3 R;
    R << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera x right, y down, z forward on IMU x fwd, y left, z up
    r.T_imu_cam = slam::SE3{R, slam::Vec3(0.3, -0.1, 0.2)};
    return r;
  }
  /// The filter's process noise matched to the velocity noise: W = dt Sigma_u.
  slam::Mat6 W() const {
    slam::Vec6 d;
    d << slam::Vec3::Constant(sigma_v * sigma_v * dt), slam::Vec3::Constant(sigma_w * sigma_w * dt);
    return d.asDiagonal();
  }
  /// The true body twist of segment k (2 s each): forward 2 m/s on a loop of about 20 s.
  slam::Vec6 twist(int step) const {
    const int k = static_cast<int>(step * dt / 2.0);
    slam::Vec6 u;
    u << 2.0 + 0.3 * std::sin(0.9 * k), 0.0, 0.05 * std::sin(1.3 * k), 0.02 * std::sin(1.7 * k),
        0.03 * std::cos(1.1 * k), 2.0 * M_PI / 20.0 + 0.08 * std::sin(0.7 * k);
    return u;
  }
};

struct VislamRun {
  std::vector<slam::SensorEvent> events;
  std::vector<slam::SE3> truth_wi;   ///< IMU pose at each stereo frame
  std::vector<slam::Vec3> points;    ///< landmark positions, index = id
};

inline VislamRun simulateVislam(const VislamSim& s, std::uint64_t seed) {
  VislamRun run;
  slam::Rng map_rng(seed, 0, "map"), noise_v(seed, 0, "velocity"), noise_px(seed, 0, "pixels");
  const double R = 2.0 / (2.0 * M_PI / 20.0);  // loop radius, centre (0, R)
  for (int i = 0; i < s.landmarks; ++i) {
    const double a = map_rng.uniform(0, 2 * M_PI);
    const bool outside = i % 3 != 0;
    const double r = outside ? map_rng.uniform(R + 3, R + 10) : map_rng.uniform(1.0, R - 2.5);
    run.points.emplace_back(r * std::cos(a), R + r * std::sin(a), map_rng.uniform(-1.0, 3.0));
  }
  const slam::StereoRig rig = s.rig();
  slam::SE3 T;  // IMU pose at the current step
  for (int j = 0; j <= s.frames * s.steps_per_frame; ++j) {
    const double t = j * s.dt;
    if (j % s.steps_per_frame == 0 && j > 0) {
      slam::StereoFrame f;
      f.index = j / s.steps_per_frame - 1;
      f.t = t;
      for (int i = 0; i < s.landmarks; ++i) {
        const slam::Vec3 p_c = slam::cameraPoint(rig, T, run.points[static_cast<std::size_t>(i)]);
        if (p_c.z() < 0.5 || p_c.z() > s.max_depth) continue;
        slam::Vec4 z = slam::stereoProject(rig, T, run.points[static_cast<std::size_t>(i)]);
        if (z(0) < 0 || z(0) >= rig.width || z(2) < 0 || z(2) >= rig.width || z(1) < 0 || z(1) >= rig.height) continue;
        for (int c = 0; c < 4; ++c) z(c) += noise_px.normal(0.0, s.sigma_px);
        f.features.push_back({i, z, s.sigma_px});
      }
      run.events.push_back({t, 1, f});
      run.truth_wi.push_back(T);
    }
    if (j == s.frames * s.steps_per_frame) break;
    const slam::Vec6 u = s.twist(j);
    slam::BodyVelocity bv;
    bv.t = t;
    bv.v_b = u.head<3>() + slam::Vec3(noise_v.normal(0, s.sigma_v), noise_v.normal(0, s.sigma_v), noise_v.normal(0, s.sigma_v));
    bv.w_b = u.tail<3>() + slam::Vec3(noise_v.normal(0, s.sigma_w), noise_v.normal(0, s.sigma_w), noise_v.normal(0, s.sigma_w));
    run.events.push_back({t, 0, bv});
    T = slam::compose(T, slam::se3Exp(s.dt * u));
  }
  return run;
}

/// Per-frame pose NEES (camera pose, NEES convention) and position error of a filter on a run.
struct VislamScore {
  std::vector<double> nees, position_error;
  bool diverged = false;
};

inline VislamScore runVislam(const VislamSim& s, const VislamRun& run, slam::VislamOptions o) {
  o.W = s.W();
  slam::VislamEkf::InitialPose init;
  init.T_wi = slam::SE3::Identity();
  slam::VislamEkf ekf(s.rig(), o, init);
  if (o.mode == slam::VislamMode::Localize)
    for (std::size_t i = 0; i < run.points.size(); ++i) ekf.addKnownLandmark(static_cast<int>(i), run.points[i]);
  VislamScore score;
  std::size_t k = 0;
  for (const slam::SensorEvent& e : run.events) {
    ekf.process(e);
    if (e.kind() != slam::SensorKind::Stereo) continue;
    const slam::CameraEstimate c = *ekf.camera();
    const slam::SE3 truth = slam::compose(run.truth_wi[k++], s.rig().T_imu_cam);
    const slam::Vec6 err = slam::poseMinus(truth, c.T_wc);
    score.nees.push_back(err.dot(c.P_pose.ldlt().solve(err)));
    score.position_error.push_back(err.head<3>().norm());
  }
  score.diverged = ekf.diverged();
  return score;
}

}  // namespace slam_test
