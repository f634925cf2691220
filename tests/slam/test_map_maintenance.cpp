// MonoSlam's map maintenance (docs/monoslam.md, "Map maintenance"): the target number of
// visible features (with the matched-count trigger off, only it adds features; beyond the
// grid's free cells new features are spread by farthest-point choice), forgetting features
// long out of view when the map is full, and starting deleted ids again after a wait. The
// camera moves along x at 0.4 m/s past a wall of points (tests/slam/wall_scene.hpp).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <vector>

#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/wall_scene.hpp"

using namespace slam;
using namespace slam_test;

namespace {

// A wall 15 m long (x from -3 to 12): the camera's view slides along it and leaves its
// first part behind. Points 0-5 (the known ones) lie in the first view.
Wall longWall(Rng& rng, int n) {
  Wall w;
  const Eigen::Vector3d known[6] = {{-1.5, 4.5, 0.5}, {-0.5, 5.5, 2.5}, {0.5, 4.2, 1.0},
                                    {1.5, 5.0, 2.0}, {-1.0, 5.8, 1.8}, {1.0, 4.8, 0.3}};
  for (const Eigen::Vector3d& p : known) w.points.push_back(p);
  for (int i = 6; i < n; ++i) w.points.emplace_back(-3.0 + 15.0 * rng.uniform(), 4.0 + 2.0 * rng.uniform(), 3.0 * rng.uniform());
  return w;
}

}  // namespace

TEST_CASE("target_visible: with the matched-count trigger off, only the target adds features, and it keeps them in view",
          "[monoslam][unit]") {
  // Seed 3, 120 frames (4 s), the wall of wall_scene.hpp (150 points); min_matched 0, so the
  // old trigger never fires. Target 25 exceeds the grid's 20 cells: the farthest-point
  // choice has to add the rest.
  MonoSlamOptions o;
  o.min_matched = 0;
  for (const int target : {0, 25}) {
    o.target_visible = target;
    Rng rng(3, 0, "target visible");
    const Wall w = makeWall(rng);
    MonoSlam f = makeFilter(w, o);
    int short_frames = 0, most_visible = 0;
    for (int k = 1; k <= 120; ++k) {
      const double t = k / 30.0;
      f.predict(t);
      f.update(w.measure(k, t, rng));
      REQUIRE_FALSE(f.diverged());
      most_visible = std::max(most_visible, f.report().predicted_visible);
      // Features drift out of view between frames; five a frame replace them.
      if (k > 10 && f.report().predicted_visible < target - 5) ++short_frames;
    }
    INFO("target " << target);
    if (target == 0) {
      CHECK(f.landmarks().size() == 6);  // the known points only
    } else {
      CHECK(short_frames == 0);
      CHECK(most_visible >= target);
      CHECK(f.report().landmarks <= o.max_landmarks);
    }
  }
}

TEST_CASE("target_visible: beyond the grid's free cells new features are spread over the image", "[monoslam][unit]") {
  // One grid cell, taken by the known points: every new feature comes from the farthest-point
  // choice. Five at the first frame (seed 5, about 100 measurements over 640 x 480 px); their
  // pixels and the known points' are at least 50 px apart (measured 114 px; the first five
  // unmapped ids, a random choice, 15 px).
  MonoSlamOptions o;
  o.min_matched = 0;
  o.grid_cols = o.grid_rows = 1;
  o.target_visible = 16;
  Rng rng(5, 0, "spread");
  const Wall w = makeWall(rng);
  MonoSlam f = makeFilter(w, o);  // five new features a frame
  const Frame z = w.measure(1, 1 / 30.0, rng);
  f.predict(z.t);
  f.update(z);
  REQUIRE(f.report().added == 5);
  std::vector<Eigen::Vector2d> picked, first_by_id;
  for (const FeatureMeasurement& m : z.features) {
    if (m.id >= 1000 || f.hasFeature(m.id)) picked.push_back(m.uv);
    else if (first_by_id.size() < 5 && m.id < 1000) first_by_id.push_back(m.uv);
  }
  REQUIRE(picked.size() == 6 + 5);
  auto closest = [](const std::vector<Eigen::Vector2d>& v) {
    double d = INFINITY;
    for (std::size_t i = 0; i < v.size(); ++i)
      for (std::size_t j = i + 1; j < v.size(); ++j) d = std::min(d, (v[i] - v[j]).norm());
    return d;
  };
  std::vector<Eigen::Vector2d> by_id;
  for (const FeatureMeasurement& m : z.features)
    if (m.id >= 1000) by_id.push_back(m.uv);
  by_id.insert(by_id.end(), first_by_id.begin(), first_by_id.end());
  INFO("closest pair: farthest-point picks and known points " << closest(picked) << " px, the first five ids instead "
                                                              << closest(by_id) << " px");
  CHECK(closest(picked) >= 50.0);
}

TEST_CASE("forget_after_frames: a full map forgets what it left behind and keeps mapping", "[monoslam][unit]") {
  // 360 frames (12 s, 4.8 m of travel) along a 15 m wall of 400 points (seed 7), a map of at
  // most 30 features, target 20 visible. Without forgetting, the map is full once the first
  // view's features are behind the camera and the number in view falls (8 at the end, 42 of
  // the last 120 frames below 12); with forget_after_frames 30 none is below 12.
  MonoSlamOptions o;
  o.max_landmarks = 30;
  o.target_visible = 20;
  o.min_matched = 0;
  int visible_end[2] = {0, 0}, forgotten[2] = {0, 0};
  for (const int forget : {0, 30}) {
    o.forget_after_frames = forget;
    Rng rng(7, 0, "forget");
    const Wall w = longWall(rng, 400);
    MonoSlam f = makeFilter(w, o);
    const int i = forget ? 1 : 0;
    int thin_late = 0;
    for (int k = 1; k <= 360; ++k) {
      const double t = k / 30.0;
      f.predict(t);
      f.update(w.measure(k, t, rng));
      REQUIRE_FALSE(f.diverged());
      REQUIRE(f.report().landmarks <= o.max_landmarks);
      forgotten[i] += f.report().forgotten;
      REQUIRE(f.report().forgotten == static_cast<int>(f.report().forgotten_ids.size()));
      if (k > 240 && f.report().predicted_visible < 12) ++thin_late;
      if (k == 360) visible_end[i] = f.report().predicted_visible;
    }
    INFO("forget " << forget << ": visible at the end " << visible_end[i] << ", thin frames after frame 240 " << thin_late);
    if (forget) {
      CHECK(thin_late == 0);
      CHECK(forgotten[i] > 0);
    } else {
      CHECK(thin_late > 30);  // measured 42 of the last 120 frames
    }
  }
  CHECK(forgotten[0] == 0);
  CHECK(visible_end[1] >= 15);
  CHECK(visible_end[0] < 12);
}

TEST_CASE("reinit_after_frames: a feature deleted for failed matches may start again after the wait", "[monoslam][unit]") {
  // Ten points in view, six of them known; the target maps the other four at once. Point 7
  // is hidden from frame 20 to 60: deleted for failed matches after about 10 predictions.
  // With reinit_after_frames 30 it is retired for 30 frames after its deletion and then
  // mapped again from its next measurement; with 0 it stays retired.
  Rng scene_rng(9, 0, "reinit scene");
  Wall w;
  const Eigen::Vector3d pts[10] = {{-1.5, 4.5, 0.5}, {-0.5, 5.5, 2.5}, {0.5, 4.2, 1.0}, {1.5, 5.0, 2.0}, {-1.0, 5.8, 1.8},
                                   {1.0, 4.8, 0.3},  {0.0, 5.0, 1.5},  {0.8, 4.6, 2.2}, {-0.8, 4.4, 1.0}, {0.3, 5.6, 0.6}};
  for (const Eigen::Vector3d& p : pts) w.points.push_back(p);
  for (const int wait : {0, 30}) {
    MonoSlamOptions o;
    o.target_visible = 10;
    o.reinit_after_frames = wait;
    MonoSlam f = makeFilter(w, o);
    Rng rng(9, 0, "reinit noise");
    int deleted_at = -1, back_at = -1;
    for (int k = 1; k <= 120; ++k) {
      const double t = k / 30.0;
      Frame z = w.measure(k, t, rng);
      if (k >= 20 && k < 60)
        z.features.erase(std::remove_if(z.features.begin(), z.features.end(), [](const FeatureMeasurement& m) { return m.id == 7; }),
                         z.features.end());
      f.predict(t);
      f.update(z);
      REQUIRE_FALSE(f.diverged());
      const auto& del = f.report().deleted_ids;
      if (std::find(del.begin(), del.end(), 7) != del.end()) deleted_at = k;
      if (deleted_at > 0 && back_at < 0 && f.hasFeature(7)) back_at = k;
      if (deleted_at > 0 && k > deleted_at && back_at < 0) {
        INFO("frame " << k << ", deleted at " << deleted_at);
        CHECK(f.retired(7) == (wait == 0 || k - deleted_at < wait));
      }
    }
    INFO("wait " << wait << ": deleted at " << deleted_at << ", mapped again at " << back_at);
    REQUIRE(deleted_at > 20);
    REQUIRE(deleted_at < 60);
    if (wait == 0) {
      CHECK(back_at < 0);
      CHECK(f.retired(7));
    } else {
      CHECK(back_at == std::max(60, deleted_at + wait));
      CHECK_FALSE(f.retired(7));
    }
  }
}
