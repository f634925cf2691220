// The planar range-bearing sensor (sim/planar/range_bearing_sensor.hpp): field of view, range
// interval, occlusion by a wall and by another pole through Box2D ray casts, and the statistics
// of its noise, dropout and clutter at stated sizes and seeds.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "sim/estimation_run.hpp"
#include "sim/planar/planar_run.hpp"
#include "sim/planar/range_bearing_sensor.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

namespace {

struct Streams {
  slam::Rng noise{1, 0, "planar/rb_noise"}, dropout{1, 0, "planar/rb_dropout"}, clutter{1, 0, "planar/rb_clutter"};
  sim::RangeBearingStreams get() { return {&noise, &dropout, &clutter}; }
};

std::vector<int> ids(const std::vector<slam::RangeBearing>& z) {
  std::vector<int> out;
  for (const auto& r : z) out.push_back(r.id);
  return out;
}

}  // namespace

TEST_CASE("range-bearing sensor: field of view, range and occlusion by a wall and by a pole", "[planar][unit][box2d]") {
  // The robot at the origin heading +x. Poles: 0 ahead at 3 m, 1 behind at 3 m, 2 ahead-left at
  // 45 deg and 2 m, 3 at 8 m ahead (beyond the range), 4 behind pole 0 (hidden by it), 5 to the
  // left behind a wall.
  const std::vector<slam::Vec2> poles = {{3, 0}, {-3, 0}, {std::sqrt(2.0), std::sqrt(2.0)}, {8, 0.5}, {4.5, 0.0}, {0, 4}};
  sim::WallConfig wall;
  wall.from = {-1, 2.5};
  wall.to = {1, 2.5};
  sim::PlanarRobotBody world(slam::Vec3::Zero(), {wall}, {});
  world.addPoles(poles, 0.1);
  sim::RangeBearingSensorOptions o;
  o.min_range = 0.5;
  o.max_range = 6.0;
  o.fov = M_PI;  // the frontal half-plane
  o.sigma_range = 1e-9;
  o.sigma_bearing = 1e-9;
  Streams s;
  int visible = 0;
  auto z = sim::measureRangeBearing(slam::Vec3::Zero(), poles, &world, o, s.get(), &visible);
  CHECK(ids(z) == std::vector<int>{0, 2});
  CHECK(visible == 2);
  CHECK(z[0].range == Approx(3.0).margin(1e-6));
  CHECK(z[1].bearing == Approx(M_PI / 4).margin(1e-6));
  // All round, without occlusion: every pole within range, 4 and 5 included.
  o.fov = 2 * M_PI;
  o.occlusion = false;
  z = sim::measureRangeBearing(slam::Vec3::Zero(), poles, &world, o, s.get());
  CHECK(ids(z) == std::vector<int>{0, 1, 2, 4, 5});
  // All round with occlusion: 4 (behind pole 0) and 5 (behind the wall) hidden.
  o.occlusion = true;
  z = sim::measureRangeBearing(slam::Vec3::Zero(), poles, &world, o, s.get());
  CHECK(ids(z) == std::vector<int>{0, 1, 2});
  // From (0, 3.5), above the wall, pole 5 is in view at 0.5 m.
  const std::vector<int> above = ids(sim::measureRangeBearing(slam::Vec3(0, 3.5, 0), poles, &world, o, s.get()));
  CHECK(std::find(above.begin(), above.end(), 5) != above.end());
}

TEST_CASE("range-bearing sensor: noise, dropout and clutter have the configured statistics", "[planar][statistical]") {
  // 20000 scans of one pole at 3 m ahead, seed 1: range and bearing errors' sd within 3 % of
  // sigma (the sd's standard error is sigma / sqrt(2 n) = 0.5 %), the dropout fraction within
  // 0.01 of 0.2 (standard error 0.0028), the mean clutter count within 0.05 of 1.5 (0.0087).
  const std::vector<slam::Vec2> poles = {{3, 0}};
  sim::RangeBearingSensorOptions o;
  o.dropout = 0.2;
  o.clutter = 1.5;
  o.sigma_range = 0.1;
  o.sigma_bearing = 0.05;
  Streams s;
  const int n = 20000;
  int returned = 0;
  long clutter = 0;
  double sr = 0.0, sb = 0.0;
  for (int k = 0; k < n; ++k) {
    for (const slam::RangeBearing& r : sim::measureRangeBearing(slam::Vec3::Zero(), poles, nullptr, o, s.get())) {
      if (r.id < 0) {
        ++clutter;
        CHECK((r.range >= o.min_range && r.range <= o.max_range));
        continue;
      }
      ++returned;
      sr += (r.range - 3.0) * (r.range - 3.0);
      sb += r.bearing * r.bearing;
    }
  }
  CHECK(std::sqrt(sr / returned) == Approx(0.1).epsilon(0.03));
  CHECK(std::sqrt(sb / returned) == Approx(0.05).epsilon(0.03));
  CHECK(1.0 - static_cast<double>(returned) / n == Approx(0.2).margin(0.01));
  CHECK(static_cast<double>(clutter) / n == Approx(1.5).margin(0.05));
}

TEST_CASE("huang_circles with the sensor model: poles, dropout and clutter through the CLI path", "[planar][scenario][box2d]") {
  // 10 runs x 300 s, seed 1, the ideal EKF; the sensor model with Huang's range and noise,
  // dropout 0.2 and 1 clutter return a scan (ignored: known association takes returns with ids).
  const std::string file = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/huang_circles.yaml";
  const std::vector<std::string> ov = {"duration=300", "estimator.type=ideal_ekf", "robot.truth=box2d",
                                       "robot.sensor={dropout: 0.2, clutter_per_scan: 1}"};
  const sim::LoadResult lr = sim::loadScenarioFile(file, ov);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  const sim::Scenario s = *lr.scenario;
  std::vector<double> sum(static_cast<std::size_t>(s.frameCount()), 0.0);
  long clutter = 0, returns = 0;
  for (int run = 0; run < 10; ++run) {
    sim::PlanarRun src(s, static_cast<std::uint64_t>(run));
    while (!src.done())
      for (const slam::SensorEvent& e : src.next())
        if (const auto* scan = std::get_if<slam::RangeBearingScan>(&e.data))
          for (const slam::RangeBearing& r : scan->returns) (r.id < 0 ? clutter : returns) += 1;
    sim::RunOptions o;
    o.run = static_cast<std::uint64_t>(run);
    const sim::RunResult r = sim::runEstimator(s, o);
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += r.frames[k].nees_pose;
  }
  CHECK(static_cast<double>(clutter) / (10.0 * s.frameCount()) == Approx(1.0).margin(0.1));
  const sim::ChiSquareBand band = sim::aneesBand(3, 10);
  int in = 0, scored = 0;
  for (std::size_t k = 2; k < sum.size(); ++k) {
    if (!std::isfinite(sum[k])) continue;
    ++scored;
    in += band.contains(sum[k] / 10.0) ? 1 : 0;
  }
  INFO("in band " << in << " of " << scored << ", returns " << returns << ", clutter " << clutter);
  CHECK(scored == 299);
  CHECK(static_cast<double>(in) / scored >= 0.85);
}
