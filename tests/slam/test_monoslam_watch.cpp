// MonoSlam's consistency watch and suspended features: the mean-innovation statistic's
// false-flag rate on a consistent run and its power against a point that starts to move;
// a suspended feature is neither fused nor deleted, and resumes with its estimate.
#include <algorithm>
#include <catch2/catch.hpp>
#include <vector>

#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"

using namespace slam;

namespace {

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

Wall makeWall(Rng& rng) {
  Wall w;
  for (int i = 0; i < 150; ++i)
    w.points.emplace_back(-3.0 + 8.0 * rng.uniform(), 4.0 + 2.0 * rng.uniform(), 3.0 * rng.uniform());
  return w;
}

MonoSlam makeFilter(const Wall& w, const MonoSlamOptions& base) {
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

}  // namespace

TEST_CASE("mean-innovation watch: false flags on a consistent run near 1 - p per window", "[monoslam][statistical]") {
  // 10 runs of 4 s (seeds 1..10), window 8 at p = 0.99: each evaluation of a static feature's
  // window is a chi-square(2) test of size 0.01; overlapping windows are correlated, so the
  // rate per evaluation is compared with a loose bound. Measured: 146 flags in at most 25094
  // evaluations (0.0058).
  MonoSlamOptions o;
  o.consistency_window = 8;
  o.consistency_probability = 0.99;
  o.consistency_statistic = MonoSlamOptions::ConsistencyStatistic::MeanInnovation;
  long evaluations = 0, flags = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    Rng rng(seed, 0, "watch static");
    const Wall w = makeWall(rng);
    MonoSlam f = makeFilter(w, o);
    for (int k = 1; k <= 120; ++k) {
      const double t = k / 30.0;
      f.predict(t);
      f.update(w.measure(k, t, rng));
      REQUIRE_FALSE(f.diverged());
      flags += static_cast<long>(f.report().inconsistent.size());
      evaluations += f.report().matched;  // an upper bound of the windows evaluated
    }
  }
  INFO("flags " << flags << " of at most " << evaluations << " evaluations");
  CHECK(flags > 0);
  CHECK(static_cast<double>(flags) / static_cast<double>(evaluations) < 0.02);
}

TEST_CASE("mean-innovation watch flags a map point that starts to move within half a second", "[monoslam][unit]") {
  // A mapped wall point starts to rise at 0.3 m/s after 2 s (about 4 px/s of image motion at
  // 5 m). Frames from the start of the motion to the first flag, 10 seeds, window 8, p 0.999.
  auto delay = [](MonoSlamOptions::ConsistencyStatistic stat, std::uint64_t seed) {
    MonoSlamOptions o;
    o.consistency_window = 8;
    o.consistency_probability = 0.999;
    o.consistency_statistic = stat;
    Rng rng(seed, 0, "watch mover");
    Wall w = makeWall(rng);
    MonoSlam f = makeFilter(w, o);
    const int start = 60;
    for (int k = 1; k <= 150; ++k) {
      const double t = k / 30.0;
      if (k == start) {
        // The mover: a mapped, measured point at this frame.
        for (const LandmarkEstimate& l : f.landmarks())
          if (!l.known && l.id >= 6) { w.mover = l.id; break; }
        w.speed = 0.3;
        w.start = t;
      }
      f.predict(t);
      f.update(w.measure(k, t, rng));
      if (f.diverged()) return 1000;
      if (w.mover >= 0 && std::count(f.report().inconsistent.begin(), f.report().inconsistent.end(), w.mover)) return k - start;
      if (w.mover >= 0 && !f.hasFeature(w.mover)) return 500;  // deleted for failed matches first
    }
    return 1000;
  };
  int mean_sum = 0, chi2_sum = 0, mean_found = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const int dm = delay(MonoSlamOptions::ConsistencyStatistic::MeanInnovation, seed);
    const int dc = delay(MonoSlamOptions::ConsistencyStatistic::ChiSquareSum, seed);
    mean_found += dm < 100 ? 1 : 0;
    mean_sum += std::min(dm, 100);
    chi2_sum += std::min(dc, 100);
  }
  // Measured: 141 and 136 frames, about half a second each. Against a point that moves this
  // fast the two are alike; the mean's gain is in what it leaves alone (docs/results.md).
  INFO("frames to the first flag, summed over 10 seeds (100 = none): mean innovation " << mean_sum << ", chi-square sum " << chi2_sum);
  CHECK(mean_found >= 9);
  CHECK(mean_sum <= 300);
  CHECK(mean_sum <= 2 * chi2_sum);
}

TEST_CASE("a suspended feature is not fused, not deleted, not in landmarks(), and resumes with its estimate", "[monoslam][unit]") {
  Rng rng(3, 0, "suspend");
  const Wall w = makeWall(rng);
  MonoSlamOptions o;
  o.consistency_window = 8;
  MonoSlam f = makeFilter(w, o);
  int k = 1;
  for (; k <= 40; ++k) {
    f.predict(k / 30.0);
    f.update(w.measure(k, k / 30.0, rng));
  }
  // The visible map feature furthest right: the camera moves right, so it stays in view.
  int id = -1;
  double u_max = 0.0;
  for (const MeasurementPrediction& p : f.predictMeasurements(1.0))
    if (p.id < 1000 && p.uv.x() > u_max) id = p.id, u_max = p.uv.x();
  REQUIRE(id >= 0);
  CHECK_FALSE(f.suspend(1000));  // a known-target point
  CHECK_FALSE(f.suspend(-5));    // unknown
  CHECK_FALSE(f.resume(id));     // not suspended
  REQUIRE(f.suspend(id));
  CHECK(f.suspended(id));
  auto listed = [&]() {
    for (const LandmarkEstimate& l : f.landmarks()) if (l.id == id) return true;
    return false;
  };
  auto predicted = [&]() {
    for (const MeasurementPrediction& p : f.predictMeasurements(1.0)) if (p.id == id) return true;
    return false;
  };
  CHECK_FALSE(listed());
  CHECK_FALSE(predicted());
  // 30 frames of measurements 40 px off: a fused or judged feature would be gated and deleted.
  for (; k <= 70; ++k) {
    f.predict(k / 30.0);
    Frame fr = w.measure(k, k / 30.0, rng);
    for (FeatureMeasurement& m : fr.features)
      if (m.id == id) m.uv.x() += 40.0;
    const int visible = static_cast<int>(f.predictMeasurements(1.0).size());
    f.update(fr);
    CHECK(f.report().predicted_visible == visible);  // the suspended one is not predicted
    CHECK(std::count(f.report().inconsistent.begin(), f.report().inconsistent.end(), id) == 0);
  }
  CHECK(f.hasFeature(id));
  CHECK_FALSE(f.retired(id));
  REQUIRE(f.resume(id));
  CHECK_FALSE(f.suspended(id));
  CHECK(listed());
  f.predict(k / 30.0);
  CHECK(predicted());
  f.update(w.measure(k, k / 30.0, rng));
  CHECK(f.removeFeature(id));
  CHECK_FALSE(f.hasFeature(id));
}
