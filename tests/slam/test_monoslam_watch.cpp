// MonoSlam's consistency watch and suspended features: the mean-innovation statistic's
// false-flag rate on a consistent run and its power against a point that starts to move;
// a suspended feature is neither fused nor deleted, and resumes with its estimate.
#include <algorithm>
#include <catch2/catch.hpp>
#include <vector>

#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/wall_scene.hpp"

using namespace slam;
using namespace slam_test;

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
