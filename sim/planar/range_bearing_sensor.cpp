#include "sim/planar/range_bearing_sensor.hpp"

#include <cmath>

#include "slam/planar/range_bearing.hpp"

namespace sim {

std::vector<slam::RangeBearing> measureRangeBearing(const slam::Vec3& x, const std::vector<slam::Vec2>& landmarks,
                                                    const PlanarRobotBody* world, const RangeBearingSensorOptions& o,
                                                    const RangeBearingStreams& rng, int* visible) {
  std::vector<slam::RangeBearing> out;
  int seen = 0;
  const double half = 0.5 * o.fov;
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const slam::Vec2 z = slam::rangeBearing(x, landmarks[i]);
    // Draws for every pole, seen or not: one pole's noise does not depend on which others are seen.
    const double n_r = rng.noise->normal(), n_b = rng.noise->normal();
    const double u = rng.dropout->uniform(0.0, 1.0);
    if (z(0) < o.min_range || z(0) > o.max_range || std::abs(z(1)) > half) continue;
    if (o.occlusion && world && world->occluded(x.head<2>(), static_cast<int>(i))) continue;
    ++seen;
    if (u < o.dropout) continue;
    slam::RangeBearing r;
    r.id = static_cast<int>(i);
    r.range = z(0) + o.sigma_range * n_r;
    r.bearing = slam::wrapAngle(z(1) + o.sigma_bearing * n_b);
    r.sigma_range = o.sigma_range;
    r.sigma_bearing = o.sigma_bearing;
    out.push_back(r);
  }
  if (o.clutter > 0.0) {
    // Poisson count by inversion of its cumulative distribution.
    const double u = rng.clutter->uniform(0.0, 1.0);
    int k = 0;
    double p = std::exp(-o.clutter), cdf = p;
    while (u > cdf && k < 10000) {
      ++k;
      p *= o.clutter / k;
      cdf += p;
    }
    for (int j = 0; j < k; ++j) {
      slam::RangeBearing r;
      r.id = -1;
      r.range = rng.clutter->uniform(o.min_range, o.max_range);
      r.bearing = slam::wrapAngle(rng.clutter->uniform(-half, half));
      r.sigma_range = o.sigma_range;
      r.sigma_bearing = o.sigma_bearing;
      out.push_back(r);
    }
  }
  if (visible) *visible = seen;
  return out;
}

}  // namespace sim
