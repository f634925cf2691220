#pragma once
// The MonoSlam tests' shared scene: a camera moving along x at 0.4 m/s past a wall of 150
// random points at y = 4..6, measured with 1 px noise, six of them known; optionally one
// point starts to move. Used by test_monoslam_predictions.cpp and test_monoslam_watch.cpp.
#include <algorithm>
#include <vector>

#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"

namespace slam_test {

using namespace slam;

// A camera moving along x at 0.4 m/s past a wall of points at y = 4..6 (1 px noise). Point
// `mover` (if >= 0) moves along z at `speed` [m/s] from time `start` on. Points 0-5 are
// known (ids 1000 + i).
struct Wall {
  Pinhole cam;
  std::vector<Eigen::Vector3d> points;
  int mover = -1;
  double speed = 0.0, start = 0.0;
  SE3 pose(double t) const {
    SE3 T;
    T.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // looking along +y
    T.t = Eigen::Vector3d(0.4 * t, 0.0, 1.5);
    return T;
  }
  Eigen::Vector3d point(std::size_t i, double t) const {
    Eigen::Vector3d p = points[i];
    if (static_cast<int>(i) == mover && t > start) p.z() += speed * (t - start);
    return p;
  }
  Frame measure(int k, double t, Rng& rng) const {
    Frame f;
    f.index = k;
    f.t = t;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p = point(i, t);
      if ((pose(t).R.transpose() * (p - pose(t).t)).z() <= 0.1) continue;
      const Eigen::Vector2d uv = projectWorld(cam, pose(t), p) + Eigen::Vector2d(rng.normal(), rng.normal());
      if (!inImage(cam, uv, 2.0)) continue;
      f.features.push_back({i < 6 ? 1000 + static_cast<int>(i) : static_cast<int>(i), uv, 1.0});
    }
    std::sort(f.features.begin(), f.features.end(),
              [](const FeatureMeasurement& a, const FeatureMeasurement& b) { return a.id < b.id; });
    return f;
  }
};

inline Wall makeWall(Rng& rng) {
  Wall w;
  for (int i = 0; i < 150; ++i)
    w.points.emplace_back(-3.0 + 8.0 * rng.uniform(), 4.0 + 2.0 * rng.uniform(), 3.0 * rng.uniform());
  return w;
}

inline MonoSlam makeFilter(const Wall& w, const MonoSlamOptions& base) {
  MonoSlamOptions o = base;
  o.max_new_per_frame = 5;
  o.process.sigma_linear_acc = 0.05;
  o.process.sigma_angular_acc = 0.05;
  MonoSlam::InitialCamera ic;
  ic.T_wc = w.pose(0.0);
  ic.v_w = Eigen::Vector3d(0.4, 0, 0);
  ic.sigma_velocity = 0.01;
  ic.sigma_angular_velocity = 0.01;
  MonoSlam f(w.cam, o, ic);
  for (int i = 0; i < 6; ++i) f.addKnownLandmark(1000 + i, w.points[static_cast<std::size_t>(i)], 1e-6 * Eigen::Matrix3d::Identity());
  return f;
}

}  // namespace slam_test
