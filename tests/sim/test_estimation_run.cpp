// MonoSLAM through the run loop: consistency where the EKF is expected to be consistent,
// feature management, divergence as a reported outcome, determinism of the run's files.
#include <unistd.h>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include "tests/support/files.hpp"
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

namespace fs = std::filesystem;

namespace {

// A camera translating at constant velocity in front of a textured wall with a known target.
const char* kWall = R"(
duration: 3
seed: 1
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  trajectory: {type: linear, position: [-1, 0, 1.2], yaw_deg: 90, velocity: [0.3, 0, 0]}
world:
  target:
    points: [[-0.5, 2.95, 0.8], [0.0, 2.95, 0.8], [0.5, 2.95, 0.8], [-0.5, 2.95, 1.5], [0.0, 2.95, 1.5], [0.5, 2.95, 1.5]]
  walls:
    - {name: north, from: [4, 3], to: [-4, 3]}
  points:
    - {type: walls, count: 300}
sensor: {pixel_sigma_px: 1.0}
)";

sim::Scenario wall(std::vector<std::string> overrides) {
  sim::LoadResult r = sim::loadScenarioText(kWall, "wall.yaml", overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  return *r.scenario;
}

using slambot_test::slurp;

}  // namespace

TEST_CASE("with a nearly known ego-motion the camera NEES of MonoSLAM is consistent", "[monoslam][statistical]") {
  // 10 runs (run indices 0-9, seed 1). The camera's motion is exactly constant-velocity and
  // the filter is told so (tiny process noise and initial velocity sd), which isolates the
  // landmark pipeline: initialisation, prediction, update. At frames 30, 60 and 90 the ANEES
  // over the 10 runs must lie in its two-sided 99.9% chi-square band (size 0.1% per check).
  const sim::Scenario s = wall({"estimator.process_noise.linear_acc=0.001", "estimator.process_noise.angular_acc=0.001",
                                "estimator.initial.sigma_velocity=0.0001",
                                "estimator.initial.sigma_angular_velocity_deg=0.001"});
  sim::AneesAccumulator acc(6, 0.999);
  for (int run = 0; run < 10; ++run) {
    sim::RunOptions o;
    o.run = static_cast<std::uint64_t>(run);
    const sim::RunResult r = sim::runEstimator(s, o);
    REQUIRE_FALSE(r.diverged);
    for (const auto& m : r.frames) acc.add(m.frame, run, m.nees_pose);
  }
  for (int frame : {30, 60, 90}) {
    const auto f = acc.frame(frame);
    INFO("frame " << frame << " ANEES " << f.anees << " band [" << f.band.lower << ", " << f.band.upper << "]");
    CHECK(f.count == 10);
    CHECK(f.inside);
  }
}

TEST_CASE("the map respects its size cap and features keep being matched", "[monoslam][scenario]") {
  const sim::Scenario s = wall({"estimator.max_landmarks=20"});
  const sim::RunResult r = sim::runEstimator(s, {});
  REQUIRE_FALSE(r.diverged);
  for (const auto& m : r.frames) {
    CHECK(m.landmarks <= 20);
    CHECK(m.matched <= m.measured);
    CHECK(m.measured <= m.predicted_visible);
  }
  CHECK(r.frames.back().landmarks == 20);
  CHECK(r.frames.back().matched >= 10);
  // The final map holds the 6 known target points.
  int known = 0;
  for (const auto& l : r.final_landmarks) known += l.known ? 1 : 0;
  CHECK(known == 6);
}

TEST_CASE("features initialised on outliers fail their matches and are deleted", "[monoslam][scenario]") {
  const sim::Scenario s = wall({"sensor.outlier_rate=0.2"});
  const sim::RunResult r = sim::runEstimator(s, {});
  REQUIRE_FALSE(r.diverged);
  int deleted = 0, gated = 0;
  for (const auto& m : r.frames) deleted += m.deleted, gated += m.gated;
  CHECK(gated > 50);   // outliers of mapped features are gated out
  CHECK(deleted > 0);  // and features that keep failing leave the map
}

TEST_CASE("a non-finite measurement is rejected by the gate, the filter stays healthy", "[monoslam][unit]") {
  slam::MonoSlam::InitialCamera ic;
  slam::MonoSlam f(slam::Pinhole{}, slam::MonoSlamOptions{}, ic);
  f.addKnownLandmark(0, Eigen::Vector3d(0, 0, 3), Eigen::Matrix3d::Identity() * 1e-6);
  slam::Frame fr;
  fr.features.push_back({0, Eigen::Vector2d(NAN, 240.0), 1.0});
  f.predict(0.0);
  f.update(fr);
  CHECK_FALSE(f.diverged());
  CHECK(f.report().gated == 1);
  CHECK(f.report().matched == 0);
  CHECK(f.camera().T_wc.t.allFinite());
}

TEST_CASE("a broken covariance stops the filter as a reported divergence, not a crash", "[monoslam][unit]") {
  slam::MonoSlam::InitialCamera ic;
  slam::MonoSlam f(slam::Pinhole{}, slam::MonoSlamOptions{}, ic);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Identity() * 1e-6;
  bad(1, 1) = -1e-6;  // a negative variance
  f.addKnownLandmark(0, Eigen::Vector3d(0, 0, 3), bad);
  slam::Frame fr;
  fr.features.push_back({0, Eigen::Vector2d(319.5, 239.5), 1.0});
  f.predict(0.0);
  f.update(fr);
  CHECK(f.diverged());
  CHECK(f.divergence().find("frame 0") != std::string::npos);
  f.predict(1.0);  // further calls are no-ops, not crashes
  f.update(fr);
  CHECK(f.diverged());
}

TEST_CASE("a run's files are deterministic to the byte, timing.json aside", "[monoslam][scenario]") {
  const sim::Scenario s = wall({"duration=1"});
  const fs::path a = fs::temp_directory_path() / ("slambot_run_a_" + std::to_string(::getpid()));
  const fs::path b = fs::temp_directory_path() / ("slambot_run_b_" + std::to_string(::getpid()));
  sim::writeRunDirectory(s, sim::runEstimator(s, {}), a.string(), true);
  sim::writeRunDirectory(s, sim::runEstimator(s, {}), b.string(), true);
  for (const char* f : {"truth_cam.tum", "est_cam.tum", "est_cam_cov.txt", "est_cam_ov.txt", "truth_cam_ov.txt", "metrics.csv",
                        "landmarks.csv", "summary.json"}) {
    INFO(f);
    CHECK(slurp(a / f) == slurp(b / f));
  }
  // est_cam_cov.txt: t and 21 numbers a line, one line per estimated frame.
  std::ifstream cov(a / "est_cam_cov.txt");
  std::string line;
  int rows = 0;
  while (std::getline(cov, line)) {
    if (line[0] == '#') continue;
    std::istringstream ss(line);
    double v;
    int n = 0;
    while (ss >> v) ++n;
    CHECK(n == 22);
    ++rows;
  }
  CHECK(rows == 31);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("inverse scaling features start anchored and become the world form once linear, and the world form from the first pixel is inconsistent",
          "[monoslam][statistical]") {
  // scenarios/wall_translate.yaml: constant velocity in front of a wall and the floor, a
  // target of six points on the wall, small process noise, one new feature a frame; 20 runs (run
  // indices 0-19, seed 1). The default (anchored) keeps the camera ANEES inside its two-sided
  // 99.9% band at frames 30, 60 and 90 (size 0.1% per check); the world form from the first
  // pixel (anchored: false), which freezes w r_wc at the prior mean, spends most of frames
  // 30-90 above its 95% band (fewer than half inside, where a consistent filter has about
  // 95%) with a pooled ANEES at least 20% above the anchored one's (docs/results.md has the
  // 50-run figures).
  double anchored_anees = 0.0;
  for (bool anchored : {true, false}) {
    const sim::LoadResult lr = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/wall_translate.yaml",
                                                     {std::string("estimator.anchored=") + (anchored ? "true" : "false")});
    for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
    const sim::Scenario& s = *lr.scenario;
    sim::AneesAccumulator acc(6, 0.999), acc95(6, 0.95);
    int switched = 0;
    for (int run = 0; run < 20; ++run) {
      sim::RunOptions ro;
      ro.run = static_cast<std::uint64_t>(run);
      const sim::RunResult r = sim::runEstimator(s, ro);
      REQUIRE_FALSE(r.diverged);
      for (const auto& m : r.frames) {
        acc.add(m.frame, run, m.nees_pose);
        acc95.add(m.frame, run, m.nees_pose);
        switched += m.switched;
      }
    }
    const auto sum = acc95.summary(30, 90);
    INFO("anchored " << anchored << ", features converted " << switched << ", frames 30-90: pooled ANEES "
                     << sum.anees << ", fraction inside the 95% band " << sum.fraction_inside);
    if (anchored) {
      anchored_anees = sum.anees;
      CHECK(switched > 0);
      for (int frame : {30, 60, 90}) {
        const auto f = acc.frame(frame);
        INFO("frame " << frame << " ANEES " << f.anees << " band [" << f.band.lower << ", " << f.band.upper << "]");
        CHECK(f.inside);
      }
    } else {
      CHECK(switched == 0);
      CHECK(sum.fraction_inside < 0.5);
      CHECK(sum.anees > 1.2 * anchored_anees);
    }
  }
}

TEST_CASE("with trackers on the SLAM camera MonoSLAM maps only the static features and stays consistent",
          "[monoslam][bot][statistical][scenario]") {
  // scenarios/room_walkers.yaml cut to 10 s, 10 runs (run indices 0-9, seed 7). With the
  // walkers' features mapped as if static the camera ANEES leaves its 95% band for good;
  // with trackers on (`oracle`: truth labels decide which features are moving, the trackers
  // ride on the SLAM estimate) the map holds no feature of a moving walker at the end (a walker that
  // has stopped at a wall is static, and may be mapped) and the ANEES is inside its band for
  // at least 80% of the frames (measured: 20 runs of 20 s, 0.94).
  for (bool trackers : {false, true}) {
    std::vector<std::string> o = {"duration=10"};
    if (trackers) o.push_back("estimator.type=oracle"), o.push_back("estimator.trackers={ego_motion: slam_camera}");
    const sim::LoadResult lr = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_walkers.yaml", o);
    for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
    sim::AneesAccumulator acc(6, 0.95);
    int created = 0, mapped_moving = 0;
    for (int run = 0; run < 10; ++run) {
      sim::RunOptions ro;
      ro.run = static_cast<std::uint64_t>(run);
      const sim::RunResult r = sim::runEstimator(*lr.scenario, ro);
      REQUIRE_FALSE(r.diverged);
      for (const auto& m : r.frames) acc.add(m.frame, run, m.nees_pose), created += m.tracker_created;
      for (std::size_t i = 0; i < r.final_landmark_object.size(); ++i)
        mapped_moving += r.final_landmark_object[i] >= 0 && r.final_landmark_speed[i] > sim::kMovingSpeed ? 1 : 0;
    }
    const auto sum = acc.summary();
    INFO("trackers " << trackers << ": pose ANEES " << sum.anees << ", frames inside " << sum.fraction_inside
                     << ", trackers created " << created << ", moving walker features in the final maps " << mapped_moving);
    if (trackers) {
      CHECK(created > 0);
      CHECK(mapped_moving == 0);
      CHECK(sum.fraction_inside >= 0.8);
    } else {
      CHECK(created == 0);
      CHECK(mapped_moving > 0);
      CHECK(sum.fraction_inside < 0.2);
    }
  }
}

namespace {

// Rows of numbers of a whitespace-separated text file, '#' lines skipped: an independent reader.
std::vector<std::vector<double>> numberRows(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::vector<double> row;
    double v;
    while (ss >> v) row.push_back(v);
    rows.push_back(row);
  }
  return rows;
}

Eigen::Matrix3d symmetricFromUpper(const std::vector<double>& r, int first) {
  Eigen::Matrix3d M;
  M << r[first], r[first + 1], r[first + 2], r[first + 1], r[first + 3], r[first + 4], r[first + 2], r[first + 4],
      r[first + 5];
  return M;
}

}  // namespace

TEST_CASE("est_cam_ov.txt holds the pose and covariance in ov_eval's layout: its NEES is the scorer's",
          "[monoslam][scenario]") {
  // ov_eval's Loader reads 20 numbers a line: t, position, quaternion (x y z w), then the
  // upper triangles of the orientation and the position covariance. Read back here with that
  // layout alone, the position and orientation NEES (body-frame orientation error, as ov_eval's
  // calculate_nees, up to its sign) must be metrics.csv's for every frame.
  const sim::Scenario s = wall({"duration=1"});
  const fs::path a = fs::temp_directory_path() / ("slambot_run_ov_" + std::to_string(::getpid()));
  sim::writeRunDirectory(s, sim::runEstimator(s, {}), a.string(), true);
  const auto est = numberRows(a / "est_cam_ov.txt");
  const auto truth = numberRows(a / "truth_cam_ov.txt");
  const auto metrics = [&] {
    std::ifstream in(a / "metrics.csv");
    std::string line;
    std::getline(in, line);  // header: frame,t,nees_pose,nees_position,nees_orientation,...
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::stringstream ss(line);
      std::string cell;
      for (int k = 0; k < 5 && std::getline(ss, cell, ','); ++k) row.push_back(std::stod(cell));
      rows.push_back(row);
    }
    return rows;
  }();
  REQUIRE(est.size() == 31);
  REQUIRE(truth.size() == est.size());
  REQUIRE(metrics.size() == est.size());
  auto rotation = [](const std::vector<double>& r) {
    return Eigen::Quaterniond(r[7], r[4], r[5], r[6]).normalized().toRotationMatrix();
  };
  int scored = 0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    REQUIRE(est[i].size() == 20);
    REQUIRE(truth[i].size() == 20);
    CHECK(est[i][0] == truth[i][0]);
    for (int k = 8; k < 20; ++k) CHECK(truth[i][k] == 0.0);
    const Eigen::Matrix3d P_rot = symmetricFromUpper(est[i], 8), P_pos = symmetricFromUpper(est[i], 14);
    const Eigen::Vector3d dp(truth[i][1] - est[i][1], truth[i][2] - est[i][2], truth[i][3] - est[i][3]);
    const Eigen::AngleAxisd aa(rotation(est[i]).transpose() * rotation(truth[i]));
    const Eigen::Vector3d dtheta = aa.angle() * aa.axis();
    const double nees_pos = dp.dot(P_pos.ldlt().solve(dp)), nees_rot = dtheta.dot(P_rot.ldlt().solve(dtheta));
    INFO("frame " << i);
    if (!std::isfinite(metrics[i][3])) continue;
    CHECK(nees_pos == Approx(metrics[i][3]).epsilon(1e-6));
    CHECK(nees_rot == Approx(metrics[i][4]).epsilon(1e-6));
    ++scored;
  }
  CHECK(scored >= 30);
  fs::remove_all(a);
}
