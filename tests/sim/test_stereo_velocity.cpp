// The simulated stereo pair (SensorConfig::stereo) and the velocity output of the IMU
// (ImuConfig::Output::Velocity), the two sensors of the visual-inertial EKF on SE(3) (issue 20):
// the right pixels against an independent projection of each point into the right camera, the
// noise against chi-square bounds, the velocities against numerical derivatives of the IMU's
// true pose, the mono measurements unchanged by either, and the scenario keys' checks.
#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "sim/imu_sensor.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulated_run.hpp"
#include "sim/simulation.hpp"
#include "slam/geometry/so3.hpp"

namespace {

sim::Scenario roomStatic(const std::vector<std::string>& overrides = {}) {
  sim::LoadResult r = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml", overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(r.ok());
  return *r.scenario;
}

const std::string kStereo = "sensor.stereo={baseline: 0.3, min_disparity_px: 2}";

}  // namespace

TEST_CASE("stereo pixels: the left one is the mono measurement, the right one the point in the right camera plus noise",
          "[unit][stereo]") {
  const sim::Scenario s = roomStatic({"duration=1", kStereo});
  sim::Simulation sim(s, 2);
  const slam::Pinhole& K = s.camera.intrinsics;
  std::map<int, Eigen::Vector3d> points;
  for (const sim::StaticPoint& p : sim.world().staticPoints()) points[p.id] = p.p_w;
  double chi2 = 0.0;
  long n = 0, left_total = 0;
  while (!sim.done()) {
    const sim::SimFrame& f = sim.step();
    REQUIRE(f.stereo);
    REQUIRE(f.stereo->features.size() == f.stereo_truth.size());
    CHECK(f.stereo->index == f.index);
    left_total += static_cast<long>(f.measurements.features.size());
    std::map<int, Eigen::Vector2d> left;
    for (const slam::FeatureMeasurement& m : f.measurements.features) left[m.id] = m.uv;
    for (std::size_t i = 0; i < f.stereo->features.size(); ++i) {
      const slam::StereoFeature& sf = f.stereo->features[i];
      const sim::StereoTruth& tr = f.stereo_truth[i];
      REQUIRE(left.count(sf.id));
      CHECK(sf.z.head<2>() == left[sf.id]);
      // Independent projection: the point in the right camera, x_r = x_l - b.
      const Eigen::Vector3d q = f.camera.T_wc.R.transpose() * (points.at(sf.id) - f.camera.T_wc.t);
      const Eigen::Vector2d uv_r(K.fx * (q.x() - 0.3) / q.z() + K.cx, K.fy * q.y() / q.z() + K.cy);
      CHECK((tr.z_true.tail<2>() - uv_r).norm() < 1e-9);
      CHECK(tr.z_true(1) == Approx(tr.z_true(3)).margin(1e-9));  // rectified: same row
      CHECK(tr.z_true(0) - tr.z_true(2) >= 2.0);                   // the disparity limit
      CHECK(tr.z_true(2) >= 0.0);
      CHECK(tr.z_true(2) <= K.width);
      const Eigen::Vector2d e = (sf.z.tail<2>() - tr.z_true.tail<2>()) / sf.sigma;
      chi2 += e.squaredNorm();
      n += 2;
    }
  }
  // Some left points fall out of the right image or below the disparity limit, most do not.
  CHECK(n / 2 < left_total);
  CHECK(n / 2 > left_total / 2);
  // Sum of squared normalised right-pixel errors: chi-square with n dof; two-sided test of
  // size 0.01 (seed 1, run 2).
  const boost::math::chi_squared dist(static_cast<double>(n));
  INFO("chi2 " << chi2 << " over " << n << " dof");
  CHECK(chi2 > boost::math::quantile(dist, 0.005));
  CHECK(chi2 < boost::math::quantile(dist, 0.995));
}

TEST_CASE("adding the stereo pair or a velocity IMU changes no mono measurement", "[unit][stereo][imu]") {
  sim::Simulation plain(roomStatic({"duration=0.5"}), 1);
  sim::Simulation both(roomStatic({"duration=0.5", kStereo, "sensors=[{imu: {output: velocity, rate_hz: 50}}]"}), 1);
  while (!plain.done()) {
    const sim::SimFrame& a = plain.step();
    const sim::SimFrame& b = both.step();
    REQUIRE(a.measurements.features.size() == b.measurements.features.size());
    for (std::size_t i = 0; i < a.measurements.features.size(); ++i)
      CHECK(a.measurements.features[i].uv == b.measurements.features[i].uv);
    CHECK_FALSE(a.stereo);
    CHECK(b.stereo);
  }
}

TEST_CASE("velocity output: the IMU frame's velocities equal numerical derivatives of its true pose, noise as stated",
          "[unit][jacobian][imu]") {
  sim::Scenario s = roomStatic({"camera.jitter.translation_mm=2", "camera.jitter.rotation_deg=0.5"});
  const sim::Simulation sim(s, 3);
  sim::ImuConfig m;
  m.output = sim::ImuConfig::Output::Velocity;
  m.t_ci = Eigen::Vector3d(0.05, -0.03, 0.02);
  m.R_ci = slam::so3Exp(Eigen::Vector3d(0.3, -1.2, 0.7));
  m.velocity_noise_density = 0.0;
  m.gyro_noise_density = 0.0;
  m.gyro_random_walk = 0.0;
  m.rate_hz = 10.0;
  sim::ImuSensor ideal(m, s.seed, 0);
  const double h = 1e-5;
  for (int k = 0; k < 30; ++k) {
    const double t = ideal.nextTime();
    const sim::ImuReading r = ideal.sample(sim.cameraAt(t));
    REQUIRE(r.velocity_output);
    if (t < h) continue;
    const slam::SE3 Tm = sim::imuPose(sim.cameraAt(t - h).T_wc, m);
    const slam::SE3 Tp = sim::imuPose(sim.cameraAt(t + h).T_wc, m);
    const Eigen::Vector3d v_num = r.T_wi.R.transpose() * (Tp.t - Tm.t) / (2 * h);
    const Eigen::Vector3d w_num = slam::so3Log(Tm.R.transpose() * Tp.R) / (2 * h);
    INFO("t " << t << " v " << r.velocity.v_b.transpose() << " numeric " << v_num.transpose());
    CHECK((r.velocity.v_b - v_num).norm() < 1e-6);
    CHECK((r.velocity.w_b - w_num).norm() < 1e-6);
    CHECK(r.velocity.v_b.norm() > 0.1);  // not trivially small
  }
  // Noise: sd = density sqrt(rate) per axis. Sum of squared normalised errors over 3 x 2000
  // samples of each part against chi-square(6000), two-sided size 0.01 (seed 1, run 5).
  m.velocity_noise_density = 0.02;
  m.gyro_noise_density = 0.003;
  m.rate_hz = 100.0;
  sim::ImuSensor noisy(m, s.seed, 5);
  double cv = 0.0, cw = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const sim::ImuReading r = noisy.sample(sim.cameraAt(noisy.nextTime()));
    cv += ((r.velocity.v_b - r.v_i) / (0.02 * 10.0)).squaredNorm();
    cw += ((r.velocity.w_b - r.ideal.omega_i) / (0.003 * 10.0)).squaredNorm();
  }
  const boost::math::chi_squared dist(3.0 * n);
  for (const double c : {cv, cw}) {
    CHECK(c > boost::math::quantile(dist, 0.005));
    CHECK(c < boost::math::quantile(dist, 0.995));
  }
}

TEST_CASE("stereo and velocity events come in the stream: velocities before the frame, stereo after the mono frame",
          "[unit][stereo][imu]") {
  sim::SimulatedRun run(roomStatic({"duration=0.3", kStereo, "sensors=[{imu: {output: velocity, rate_hz: 100}}]"}), 0);
  int frames = 0;
  while (!run.done()) {
    const std::vector<slam::SensorEvent>& ev = run.next();
    REQUIRE(ev.size() >= 2);
    CHECK(ev[ev.size() - 2].kind() == slam::SensorKind::Camera);
    CHECK(ev.back().kind() == slam::SensorKind::Stereo);
    CHECK(ev.back().sensor == ev[ev.size() - 2].sensor);
    for (std::size_t i = 0; i + 2 < ev.size(); ++i) CHECK(ev[i].kind() == slam::SensorKind::BodyVelocity);
    ++frames;
  }
  CHECK(frames == 10);
}

TEST_CASE("stereo and velocity keys: ranges, the image sensor refused, the output choices listed", "[scenario][stereo]") {
  auto errorsOf = [](const std::vector<std::string>& overrides) {
    sim::LoadResult r =
        sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml", overrides);
    std::string all;
    for (const auto& e : r.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(errorsOf({"sensor.stereo={baseline: 0}"}).find("sensor.stereo.baseline") != std::string::npos);
  CHECK(errorsOf({"sensor.stereo={min_disparity_px: -1}"}).find("min_disparity_px") != std::string::npos);
  CHECK(errorsOf({"sensor.stereo={baseline: 0.5}", "sensor.type=image"}).find("is for sensor type 'projection' only") !=
        std::string::npos);
  const std::string bad = errorsOf({"sensors=[{imu: {output: speed}}]"});
  CHECK(bad.find("inertial") != std::string::npos);
  CHECK(bad.find("velocity") != std::string::npos);
  CHECK(errorsOf({kStereo, "sensors=[{imu: {output: velocity}}]"}).empty());
}
