#pragma once
// sim::measureRangeBearing: the planar robot's range-bearing sensor as a model of its own: the
// landmarks are poles (Box2D discs in the robot's world, sim/planar/robot_body.hpp), seen within
// a field of view and a range interval, hidden by walls, obstacles and other poles (a Box2D ray
// cast to the pole's centre), with Gaussian noise, dropout and clutter (returns of nothing,
// id -1). Known association: a true return carries its landmark's id. Each random part has its
// own stream, so changing one changes no other number. docs/planar-slam.md, section 15.6.

#include <vector>

#include "sim/planar/robot_body.hpp"
#include "slam/estimator/sensor_event.hpp"
#include "slam/util/rng.hpp"

namespace sim {

struct RangeBearingSensorOptions {
  double min_range = 0.5;    ///< [m]
  double max_range = 5.0;    ///< [m]
  double fov = 6.283185307179586;  ///< full field of view, centred on the robot's x axis [rad] (2 pi: all round)
  double sigma_range = 0.1;  ///< [m]
  double sigma_bearing = 0.0872664625997165;  ///< [rad]
  double dropout = 0.0;      ///< probability that a visible pole gives no return, [0, 1)
  double clutter = 0.0;      ///< mean number of clutter returns per scan (Poisson), uniform in range and field of view
  bool occlusion = true;     ///< walls, obstacles and other poles hide a pole
};

/// The random streams of the sensor ((seed, run, "planar/rb_noise" | "planar/rb_dropout" | "planar/rb_clutter")).
struct RangeBearingStreams {
  slam::Rng* noise;
  slam::Rng* dropout;
  slam::Rng* clutter;
};

/// One scan from pose x [x, y, phi] of the poles `landmarks` (occlusion through `world`, which
/// holds them as poles; null: no occlusion). Returns in landmark order, then the clutter.
/// `visible` (may be null) gets the number of poles in view and not occluded.
std::vector<slam::RangeBearing> measureRangeBearing(const slam::Vec3& x, const std::vector<slam::Vec2>& landmarks,
                                                    const PlanarRobotBody* world, const RangeBearingSensorOptions& o,
                                                    const RangeBearingStreams& rng, int* visible = nullptr);

}  // namespace sim
