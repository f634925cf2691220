#include "slam/planar/huang_circle.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "slam/planar/range_bearing.hpp"

namespace slam {

void validate(const HuangCircleConfig& c) {
  auto fail = [](const std::string& field, const std::string& expected) {
    throw std::invalid_argument("HuangCircleConfig." + field + ": expected " + expected);
  };
  if (!(c.v > 0.0)) fail("v", "> 0 m/s");
  if (!(c.w != 0.0) || !std::isfinite(c.w)) fail("w", "a finite non-zero turn rate");
  if (!(c.dt > 0.0)) fail("dt", "> 0 s");
  if (c.steps < 1) fail("steps", ">= 1");
  if (c.landmarks < 1) fail("landmarks", ">= 1");
  if (!(c.landmark_clearance >= 0.0)) fail("landmark_clearance", ">= 0 m");
  if (!(c.landmark_spread >= c.landmark_clearance) || !(c.landmark_spread < std::abs(c.v / c.w)))
    fail("landmark_spread", "in [landmark_clearance, circle radius)");
  if (!(c.min_range > 0.0) || !(c.max_range > c.min_range)) fail("min_range/max_range", "0 < min_range < max_range");
  if (!(c.sigma_v_fraction > 0.0)) fail("sigma_v_fraction", "> 0");
  if (!(c.sigma_w > 0.0)) fail("sigma_w", "> 0 rad/s");
  if (!(c.sigma_range > 0.0)) fail("sigma_range", "> 0 m");
  if (!(c.sigma_bearing > 0.0)) fail("sigma_bearing", "> 0 rad");
}

HuangCircleRun::HuangCircleRun(const HuangCircleConfig& config, std::uint64_t seed, std::uint64_t run)
    : config_(config), odometry_rng_(seed, run, "planar/odometry"), measurement_rng_(seed, run, "planar/range_bearing") {
  validate(config);
  // The circle starts at the origin heading along +x; its centre is at (0, R) (R signed by w).
  const double R = config.v / config.w;
  const Vec2 centre(0.0, R);
  Rng rng(seed, 0, "planar/landmarks");
  const double step = 2.0 * M_PI / config.landmarks;
  landmarks_.reserve(static_cast<std::size_t>(config.landmarks));
  for (int i = 0; i < config.landmarks; ++i) {
    const double angle = (i + rng.uniform(-0.5, 0.5)) * step;
    const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
    const double radius = std::abs(R) + side * rng.uniform(config.landmark_clearance, config.landmark_spread);
    // Angle measured about the centre from the start point (which is at angle -pi/2).
    landmarks_.push_back(centre + radius * Vec2(std::sin(angle), -std::cos(angle)));
  }
}

PlanarOdometry HuangCircleRun::advance() {
  x_true_ = odometryMotion(x_true_, unicycleIncrement(config_.v, config_.w, config_.dt));
  ++step_;
  const double sigma_v = config_.sigma_v_fraction * config_.v;
  const double v_m = odometry_rng_.normal(config_.v, sigma_v);
  const double w_m = odometry_rng_.normal(config_.w, config_.sigma_w);
  last_control_ = Vec2(v_m, w_m);
  PlanarOdometry o;
  Mat32 J_d_vw;
  o.d = unicycleIncrement(v_m, w_m, config_.dt, &J_d_vw);
  o.cov = J_d_vw * Vec2(sigma_v * sigma_v, config_.sigma_w * config_.sigma_w).asDiagonal() * J_d_vw.transpose();
  return o;
}

std::vector<RangeBearingObservation> HuangCircleRun::observe() {
  std::vector<RangeBearingObservation> out;
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    const Vec2 z = rangeBearing(x_true_, landmarks_[i]);
    if (z(0) < config_.min_range || z(0) > config_.max_range) continue;
    RangeBearingObservation o;
    o.landmark = static_cast<int>(i);
    o.z = Vec2(z(0) + measurement_rng_.normal(0.0, config_.sigma_range),
               wrapAngle(z(1) + measurement_rng_.normal(0.0, config_.sigma_bearing)));
    out.push_back(o);
  }
  return out;
}

}  // namespace slam
