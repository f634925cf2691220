// Pure pursuit (sim/planar/pure_pursuit.hpp) driving the Box2D car around Bailey's example
// loop: a lap completed with a bounded cross-track error, the driven path logged and replayed
// by the follower; the path geometry and the file's errors.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/planar/pure_pursuit.hpp"
#include "sim/planar/robot_body.hpp"
#include "sim/scenario_loader.hpp"
#include "slam/planar/bailey_loop.hpp"

namespace {

struct Lap {
  double time = -1.0;  // [s]; -1: not completed
  double cross_track_rms = 0.0, cross_track_max = 0.0;
  std::vector<sim::DrivenPose> driven;
};

// The car (wheelbase 4 m, steer +-30 deg) from `start` along `path`, control every 0.025 s,
// until its progress passes the path's length (or 600 s).
Lap drive(const sim::WaypointPath& path, const slam::Vec3& start) {
  const double dt = 0.025, L = 4.0, max_steer = M_PI / 6;
  sim::PlanarRobotBody car(start, {}, {});
  sim::PurePursuitOptions o;
  Lap lap;
  double s = 0.0, se = 0.0;
  long n = 0;
  for (int k = 0; k * dt < 600.0; ++k) {
    const sim::PursuitCommand c = sim::purePursuit(path, car.pose(), s, o);
    s = c.progress;
    se += c.cross_track * c.cross_track, ++n;
    lap.cross_track_max = std::max(lap.cross_track_max, c.cross_track);
    if (k % 8 == 0) lap.driven.push_back({k * dt, car.pose()});
    if (s >= path.length()) {
      lap.time = k * dt;
      break;
    }
    car.driveBicycle(c.speed, sim::steerForCurvature(c.curvature, L, max_steer), L, dt);
  }
  lap.cross_track_rms = std::sqrt(se / n);
  return lap;
}

}  // namespace

TEST_CASE("pure pursuit drives the Box2D car round Bailey's loop and replays its logged path", "[planar][unit][box2d]") {
  // The 17 waypoints of Bailey's example map as a closed path (about 635 m with its corners),
  // from the origin heading +x, lookahead 6 m, at most 3 m/s and 2 m/s^2 of lateral acceleration.
  // Measured: lap 225.6 s, cross-track RMS 0.67 m (max 2.23 m, in the corners the follower
  // cuts); the replay of the logged driven path (a pose every 0.2 s): 221.3 s, 0.66 m RMS.
  std::vector<slam::Vec2> wp = {slam::Vec2::Zero()};
  for (const slam::Vec2& p : slam::baileyExampleWaypoints()) wp.push_back(p);
  const sim::WaypointPath path(wp, true);
  const Lap lap = drive(path, slam::Vec3::Zero());
  INFO("lap " << lap.time << " s, cross-track RMS " << lap.cross_track_rms << " m, max " << lap.cross_track_max);
  REQUIRE(lap.time > 0.0);
  CHECK(lap.time > 0.9 * path.length() / 3.0);  // at most 3 m/s; the corners it cuts shorten the lap a little
  CHECK(lap.time < 1.5 * path.length() / 3.0);
  CHECK(lap.cross_track_rms < 1.0);
  CHECK(lap.cross_track_max < 4.0);

  // Log the driven path, read it back, follow it: the follower replays a path it can drive.
  const std::string file = (std::filesystem::temp_directory_path() / ("slambot_driven_" + std::to_string(::getpid()) + ".txt")).string();
  sim::writeDrivenPath(file, lap.driven);
  const std::vector<sim::DrivenPose> back = sim::readDrivenPath(file);
  REQUIRE(back.size() == lap.driven.size());
  CHECK(back[10].x(2) == lap.driven[10].x(2));  // %.17g round-trips
  std::vector<slam::Vec2> logged;
  for (const sim::DrivenPose& p : back) logged.push_back(p.x.head<2>());
  const Lap replay = drive(sim::WaypointPath(logged, true), slam::Vec3::Zero());
  INFO("replay " << replay.time << " s, cross-track RMS " << replay.cross_track_rms << " m");
  REQUIRE(replay.time > 0.0);
  CHECK(replay.cross_track_rms < lap.cross_track_rms);
  // A damaged file is refused by line.
  std::ofstream(file) << "# header\n0 1 2 0 0 0 0 1\n";
  try {
    sim::readDrivenPath(file);
    FAIL("a short line was accepted");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find(":2: expected 9 numbers") != std::string::npos);
  }
  std::filesystem::remove(file);
}

TEST_CASE("waypoint path: arc length, wrap, projection, curvature of the pure-pursuit arc", "[planar][unit]") {
  const sim::WaypointPath square({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, true);
  CHECK(square.length() == Approx(40.0));
  CHECK((square.pointAt(15.0) - slam::Vec2(10, 5)).norm() < 1e-12);
  CHECK((square.pointAt(45.0) - slam::Vec2(5, 0)).norm() < 1e-12);  // wrapped
  double ct = 0.0;
  CHECK(square.project(slam::Vec2(4, 1), 0.0, 0.0, &ct) == Approx(4.0));
  CHECK(ct == Approx(1.0));
  // Progress past one lap keeps growing (searched just after the last).
  CHECK(square.project(slam::Vec2(2, -0.5), 39.0, 10.0, &ct) == Approx(42.0));
  // A target 5 m ahead and 5 m left: kappa = 2 y / L^2 = 10 / 50.
  sim::PurePursuitOptions o;
  o.lookahead = 5.0;
  o.max_speed = 5.0;
  const sim::WaypointPath line({{0, 5}, {100, 5}}, false);
  const sim::PursuitCommand c = sim::purePursuit(line, slam::Vec3(0, 0, 0), 0.0, o);
  CHECK((c.target - slam::Vec2(5, 5)).norm() < 1e-12);
  CHECK(c.curvature == Approx(0.2));
  CHECK(c.speed == Approx(std::sqrt(2.0 / 0.2)).margin(1e-12));  // below max_speed: the lateral limit
  CHECK(sim::steerForCurvature(1.0, 4.0, M_PI / 6) == Approx(M_PI / 6));
  CHECK_THROWS_AS(sim::WaypointPath({{1, 1}}, false), std::invalid_argument);
}

TEST_CASE("bailey_loop driven by pure pursuit: a closed lap, its figures in the summary, the schema", "[planar][scenario]") {
  // robot.driver: pure_pursuit (lookahead 6 m, at most 3 m/s and 2 m/s^2, steer rate-limited to
  // 20 deg/s as Bailey's controller): the truth drives the whole course path back to the origin.
  // Measured: lap 227.3 s, cross-track RMS 0.76 m (max 3.96 m) against Bailey's waypoint
  // steering's 1.48 m (max 4.31 m), which stops at the last waypoint, 645.6 m along the 701 m path.
  const std::string file = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/bailey_loop.yaml";
  auto load = [&](const std::vector<std::string>& ov) {
    const sim::LoadResult lr = sim::loadScenarioFile(file, ov);
    for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
    REQUIRE(lr.ok());
    return *lr.scenario;
  };
  const sim::Scenario pp = load({"robot.driver=pure_pursuit"});
  const sim::CourseDrive& d = pp.planar->drive;
  INFO("lap " << d.lap_time << " s, cross-track RMS " << d.cross_track_rms << " m, max " << d.cross_track_max);
  REQUIRE(d.lap_time > 0.0);
  CHECK(d.lap_time == Approx(d.duration));  // the drive ends with the lap
  CHECK(d.lap_time > 0.9 * d.path_length / 3.0);
  CHECK(d.lap_time < 1.5 * d.path_length / 3.0);
  CHECK(d.cross_track_rms < 1.0);
  CHECK(d.cross_track_max < 5.0);
  CHECK(d.distance >= d.path_length);
  // The truth is the commands' drive: it ends back near the origin, and the run's scans cover it.
  slam::BaileyLoopRun truth(pp.planar->bailey, pp.seed, 0);
  REQUIRE(truth.steps() == static_cast<int>(std::lround(d.duration / pp.planar->bailey.dt)));
  while (truth.step() < truth.steps()) truth.advance();
  CHECK(truth.truePose().head<2>().norm() < 7.0);  // within the lookahead of where it started
  CHECK(pp.frameCount() == truth.steps() / pp.planar->bailey.observe_every + 1);
  const sim::RunResult r = sim::runEstimator(pp, {});
  REQUIRE_FALSE(r.diverged);
  const nlohmann::json j = sim::runSummary(pp, r);
  CHECK(j["driver"]["type"] == "pure_pursuit");
  CHECK(j["driver"]["lap_time_s"].get<double>() == d.lap_time);
  CHECK(j["driver"]["pursuit"]["lookahead_m"].get<double>() == 6.0);

  // Bailey's own steering, scored on the same path: never completes the closing segment, and
  // pure pursuit follows the path more closely.
  const sim::Scenario wp = load({});
  const sim::CourseDrive& w = wp.planar->drive;
  CHECK(w.lap_time < 0.0);
  CHECK(w.distance < w.path_length);
  CHECK(w.distance > 0.85 * w.path_length);
  CHECK(d.cross_track_rms < w.cross_track_rms);
  CHECK(sim::runSummary(wp, sim::runEstimator(wp, {}))["driver"]["lap_time_s"].is_null());

  // The schema.
  auto errors = [&](const std::string& scenario, const std::vector<std::string>& ov) {
    const sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + scenario, ov);
    std::string all;
    for (const auto& e : lr.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(errors("bailey_loop.yaml", {"robot.driver=pure_pursuit", "robot.pursuit={lookahead: 8, max_speed: 2.5}"}).empty());
  CHECK_THAT(errors("bailey_loop.yaml", {"robot.pursuit={lookahead: 8}"}), Catch::Contains("driver: pure_pursuit only"));
  CHECK_THAT(errors("bailey_loop.yaml", {"robot.driver=follow"}), Catch::Contains("pure_pursuit"));
  CHECK_THAT(errors("bailey_loop.yaml", {"robot.driver=pure_pursuit", "robot.pursuit={min_speed: 4}"}),
             Catch::Contains("min_speed"));
  CHECK_THAT(errors("huang_circles.yaml", {"robot.driver=pure_pursuit"}), Catch::Contains("not used by course"));
}
