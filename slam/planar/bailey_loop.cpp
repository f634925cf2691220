#include "slam/planar/bailey_loop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "slam/planar/bicycle_motion.hpp"
#include "slam/planar/range_bearing.hpp"

namespace slam {

std::vector<Vec2> baileyExampleWaypoints() {
  return {{12.6495, -41.5888}, {44.7368, -54.9844}, {85.5467, -45.0156}, {93.6464, -17.2897},
          {64.9860, 5.7632},   {71.8396, 31.6199},  {71.2165, 70.5607},  {33.5218, 76.4798},
          {12.9611, 51.5576},  {-32.5218, 67.4455}, {-74.8894, 69.0031}, {-97.3193, 41.9003},
          {-107.5997, 6.3863}, {-86.4159, -25.7009}, {-83.9237, -64.0187}, {-39.3754, -81.4642},
          {-17.5685, -51.5576}};
}

std::vector<Vec2> baileyExampleLandmarks() {
  return {{2.9922, -25.7009},   {32.8988, -33.1776},  {24.7991, -68.3801},  {75.2664, -65.5763},
          {73.7087, -35.6698},  {98.6308, 3.8941},    {49.4097, 26.9470},   {80.2508, 59.9688},
          {54.7056, 88.6293},   {13.2726, 80.8411},   {-16.3224, 49.0654},  {-65.8551, 83.6449},
          {-96.3847, 60.5919},  {-76.1355, 36.2928},  {-87.3505, -21.3396}, {-103.5498, -32.2430},
          {-92.9579, -77.7259}, {-55.8863, -55.9190}, {-35.3255, -19.1589}, {-56.1978, 16.3551},
          {-7.2882, 19.7819},   {25.7336, 3.2710},    {-19.5610, 80.1444},  {-41.7506, 46.2325},
          {25.4021, 26.8543},   {91.3870, 28.2385},   {-13.7216, -79.0338}, {-52.8454, -92.1833},
          {-86.1298, 15.0890},  {-127.0053, 22.7018}, {-25.9843, 4.7078},   {56.3508, -17.4388},
          {51.6793, -83.1863},  {21.3146, -96.3358},  {48.1757, 57.9979}};
}

void validate(const BaileyLoopConfig& c) {
  auto fail = [](const std::string& field, const std::string& expected) {
    throw std::invalid_argument("BaileyLoopConfig." + field + ": expected " + expected);
  };
  if (!(c.speed > 0.0)) fail("speed", "> 0 m/s");
  if (!(c.max_steer > 0.0 && c.max_steer < 0.5 * M_PI)) fail("max_steer", "in (0, pi/2) rad");
  if (!(c.max_steer_rate > 0.0)) fail("max_steer_rate", "> 0 rad/s");
  if (!(c.wheelbase > 0.0)) fail("wheelbase", "> 0 m");
  if (!(c.dt > 0.0)) fail("dt", "> 0 s");
  if (c.observe_every < 1) fail("observe_every", ">= 1");
  if (!(c.at_waypoint > 0.0)) fail("at_waypoint", "> 0 m");
  if (c.loops < 1) fail("loops", ">= 1");
  if (!(c.sigma_v > 0.0)) fail("sigma_v", "> 0 m/s");
  if (!(c.sigma_steer > 0.0)) fail("sigma_steer", "> 0 rad");
  if (!(c.max_range > 0.0)) fail("max_range", "> 0 m");
  if (!(c.sigma_range > 0.0)) fail("sigma_range", "> 0 m");
  if (!(c.sigma_bearing > 0.0)) fail("sigma_bearing", "> 0 rad");
  for (const Vec2& w : c.waypoints)
    if (!w.allFinite()) fail("waypoints", "finite coordinates");
  for (const Vec2& l : c.landmarks)
    if (!l.allFinite()) fail("landmarks", "finite coordinates");
  if (!c.waypoints.empty() && c.waypoints.size() < 2) fail("waypoints", "at least 2 (or none for the example map)");
}

BaileyLoopRun::BaileyLoopRun(const BaileyLoopConfig& config, std::uint64_t seed, std::uint64_t run)
    : config_(config), control_rng_(seed, run, "planar/bailey_controls"), measurement_rng_(seed, run, "planar/range_bearing") {
  validate(config);
  const std::vector<Vec2> waypoints = config.waypoints.empty() ? baileyExampleWaypoints() : config.waypoints;
  landmarks_ = config.landmarks.empty() ? baileyExampleLandmarks() : config.landmarks;
  if (!config.commands.empty()) {  // another driver's commands (validated)
    for (const Vec2& u : config.commands)
      if (!(u(0) > 0.0) || !(std::abs(u(1)) <= config.max_steer + 1e-12))
        throw std::invalid_argument("BaileyLoopConfig.commands: expected speed > 0 and |steer| <= max_steer");
    commands_ = config.commands;
    return;
  }
  // The whole true trajectory is fixed by the controller (no noise enters the truth): compute
  // its commands once, so that steps() is known before the run.
  Vec3 x = Vec3::Zero();
  double steer = 0.0;
  const std::size_t n_wp = waypoints.size();
  const std::size_t total = n_wp * static_cast<std::size_t>(config.loops);
  std::size_t target = 0;
  // A bound on the run length that no sane loop reaches (100 x the path driven at full speed);
  // a configuration whose waypoints cannot be reached fails instead of running forever.
  double path = waypoints.front().norm();
  for (std::size_t i = 0; i + 1 < n_wp; ++i) path += (waypoints[i + 1] - waypoints[i]).norm();
  path += (waypoints.front() - waypoints.back()).norm();
  const double max_steps = 100.0 * path * config.loops / (config.speed * config.dt) + 1e4;
  const double max_delta = config.max_steer_rate * config.dt;
  while (target < total) {
    const Vec2& goal = waypoints[target % n_wp];
    if ((goal - x.head<2>()).squaredNorm() < config.at_waypoint * config.at_waypoint) {
      ++target;
      continue;
    }
    if (static_cast<double>(commands_.size()) > max_steps)
      throw std::invalid_argument("BaileyLoopConfig.waypoints: waypoint " + std::to_string(target % n_wp) +
                                  " is not reached (check at_waypoint against the turning radius)");
    const Vec2 to_goal = goal - x.head<2>();
    double delta = wrapAngle(std::atan2(to_goal.y(), to_goal.x()) - x(2) - steer);
    delta = std::max(-max_delta, std::min(max_delta, delta));
    steer = std::max(-config.max_steer, std::min(config.max_steer, steer + delta));
    commands_.emplace_back(config.speed, steer);
    x = odometryMotion(x, bicycleIncrement(config.speed, steer, config.dt, config.wheelbase));
  }
}

PlanarOdometry BaileyLoopRun::advance() {
  if (step_ >= steps()) throw std::logic_error("BaileyLoopRun::advance: the run has ended");
  const Vec2& u = commands_[static_cast<std::size_t>(step_)];
  x_true_ = odometryMotion(x_true_, bicycleIncrement(u(0), u(1), config_.dt, config_.wheelbase));
  ++step_;
  const double v_m = control_rng_.normal(u(0), config_.sigma_v);
  const double g_m = control_rng_.normal(u(1), config_.sigma_steer);
  last_control_ = Vec2(v_m, g_m);
  PlanarOdometry o;
  Mat32 J_d_u;
  o.d = bicycleIncrement(v_m, g_m, config_.dt, config_.wheelbase, &J_d_u);
  o.cov = J_d_u * Vec2(config_.sigma_v * config_.sigma_v, config_.sigma_steer * config_.sigma_steer).asDiagonal() *
          J_d_u.transpose();
  if (config_.unbiased_increment) {
    const double f = std::exp(0.5 * config_.sigma_steer * config_.sigma_steer);
    o.d *= f;
    o.cov *= f * f;
  }
  return o;
}

std::vector<RangeBearingObservation> BaileyLoopRun::observe() {
  std::vector<RangeBearingObservation> out;
  const Vec2 forward(std::cos(x_true_(2)), std::sin(x_true_(2)));
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    const Vec2 rel = landmarks_[i] - x_true_.head<2>();
    if (!(rel.dot(forward) > 0.0) || rel.squaredNorm() >= config_.max_range * config_.max_range) continue;
    const Vec2 z = rangeBearing(x_true_, landmarks_[i]);
    RangeBearingObservation o;
    o.landmark = static_cast<int>(i);
    o.z = Vec2(z(0) + measurement_rng_.normal(0.0, config_.sigma_range),
               wrapAngle(z(1) + measurement_rng_.normal(0.0, config_.sigma_bearing)));
    out.push_back(o);
  }
  return out;
}

}  // namespace slam
