// MonoSlamBot on a small synthetic scene (docs/classification.md, section "MonoSLAMBOT"): the
// routing of features to the map, the trackers and the classifier; the oracle mode; a map
// feature that starts to move (suspended, re-tested, out of the map) and one flagged for a
// transient (resumed); discarded(); egoMotionFromEstimates against a difference of two poses;
// determinism. The camera translates along x at 0.4 m/s past a wall of points 4-6 m away.
#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <functional>
#include <set>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/monoslambot/monoslambot.hpp"
#include "slam/util/rng.hpp"

using namespace slam;

namespace {

// A point of the scene: p(t) = p0 + v max(0, t - start). Known-target points have ids 1000+.
struct ScenePoint {
  int id = -1;
  Vec3 p0 = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  double start = 0.0;
  Vec3 at(double t) const { return p0 + v * std::max(0.0, t - start); }
};

constexpr int kKnownBase = 1000;
constexpr int kMoverBase = 500;
constexpr int kFarId = 700;
constexpr double kRate = 30.0;  // frames per second

// The camera looks along +y from (0.4 t, 0, 1.5). 60 static wall points (ids 0..59), six of
// them known (ids 1000..1005, near the initial view), three points moving vertically from the
// start (ids 500..502) and a static point 300 m away (id 700) whose rays never get 2 deg of
// parallax in a few seconds. Pixels with 1 px noise.
struct Scene {
  Pinhole cam;
  std::vector<ScenePoint> points;
  /// Called on every frame before it is returned (hide or bias measurements).
  std::function<void(Frame&)> edit;

  static SE3 pose(double t) {
    SE3 T;
    T.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // camera z along world +y, camera y along world -z
    T.t = Vec3(0.4 * t, 0.0, 1.5);
    return T;
  }
  ScenePoint* find(int id) {
    for (ScenePoint& p : points)
      if (p.id == id) return &p;
    return nullptr;
  }
  Frame measure(int k, Rng& rng) const {
    const double t = k / kRate;
    Frame f;
    f.index = k;
    f.t = t;
    const SE3 T = pose(t);
    for (const ScenePoint& p : points) {
      const Vec3 p_w = p.at(t);
      if ((T.R.transpose() * (p_w - T.t)).z() <= 0.1) continue;
      const Eigen::Vector2d uv = projectWorld(cam, T, p_w) + Eigen::Vector2d(rng.normal(), rng.normal());
      if (!inImage(cam, uv, 2.0)) continue;
      f.features.push_back({p.id, uv, 1.0});
    }
    if (edit) edit(f);
    std::sort(f.features.begin(), f.features.end(),
              [](const FeatureMeasurement& a, const FeatureMeasurement& b) { return a.id < b.id; });
    return f;
  }
};

Scene makeScene(std::uint64_t seed) {
  Rng rng(seed, 0, "monoslambot scene");
  Scene s;
  for (int i = 0; i < 60; ++i)
    s.points.push_back({i, Vec3(rng.uniform(-2.0, 4.0), rng.uniform(4.0, 6.0), rng.uniform(0.0, 3.0))});
  const Vec3 known[6] = {{-1.0, 4.5, 0.5}, {0.0, 5.5, 2.5}, {1.0, 4.2, 1.0}, {2.0, 5.0, 2.0}, {-0.5, 5.8, 1.8}, {1.5, 4.8, 0.3}};
  for (int i = 0; i < 6; ++i) s.points.push_back({kKnownBase + i, known[i]});
  s.points.push_back({kMoverBase + 0, Vec3(0.5, 4.5, 0.5), Vec3(0, 0, 0.3)});
  s.points.push_back({kMoverBase + 1, Vec3(1.5, 5.0, 1.0), Vec3(0, 0, 0.35)});
  s.points.push_back({kMoverBase + 2, Vec3(-0.5, 4.0, 2.2), Vec3(0, 0, -0.3)});
  s.points.push_back({kFarId, Vec3(1.0, 300.0, 1.5)});
  return s;
}

bool isMover(int id) { return id >= kMoverBase && id < kMoverBase + 3; }

MonoSlamBotOptions botOptions() {
  MonoSlamBotOptions o;
  o.slam.max_landmarks = 40;
  o.slam.max_new_per_frame = 5;
  o.slam.process.sigma_linear_acc = 0.05;
  o.slam.process.sigma_angular_acc = 0.05;
  o.slam.consistency_window = 8;  // as the scenario loader sets for monoslambot
  return o;
}

MonoSlamBot makeBot(const Scene& s, const MonoSlamBotOptions& o) {
  MonoSlam::InitialCamera ic;
  ic.T_wc = Scene::pose(0.0);
  ic.v_w = Vec3(0.4, 0, 0);
  ic.sigma_velocity = 0.01;
  ic.sigma_angular_velocity = 0.01;
  MonoSlamBot bot(s.cam, o, ic);
  for (const ScenePoint& p : s.points)
    if (p.id >= kKnownBase) bot.addKnownLandmark(p.id, p.p0, 1e-6 * Eigen::Matrix3d::Identity());
  return bot;
}

// The mapped features that are neither known nor suspended.
std::vector<int> mappedIds(const MonoSlamBot& bot) {
  std::vector<int> ids;
  for (const LandmarkEstimate& l : bot.slam().landmarks())
    if (!l.known) ids.push_back(l.id);
  return ids;
}

// A mapped, converged wall point that stays in view for the rest of the test: the one with
// the largest predicted u (the camera moves right, so image points drift left).
int pickMappedFeature(const MonoSlamBot& bot) {
  int best = -1;
  double u_best = -1.0;
  std::set<int> converged;
  for (const LandmarkEstimate& l : bot.slam().landmarks())
    if (!l.known && l.converged) converged.insert(l.id);
  for (const MeasurementPrediction& p : bot.slam().predictMeasurements(1.0))
    if (converged.count(p.id) && p.uv.x() < 560.0 && p.uv.x() > u_best && p.uv.y() > 80.0 && p.uv.y() < 400.0)
      best = p.id, u_best = p.uv.x();
  return best;
}

}  // namespace

TEST_CASE("MonoSlamBot: static features enter the map, moving ones get trackers", "[monoslambot][unit]") {
  // 120 frames (4 s), scene seed 1, the classifier at its defaults (alpha 0.01, 3 rays 2 deg
  // apart, correlated rays at keyframes).
  const Scene s = makeScene(1);
  MonoSlamBot bot = makeBot(s, botOptions());
  Rng rng(1, 0, "monoslambot noise");
  int decided_static = 0, decided_moving = 0, keyframes = 0;
  for (int k = 0; k < 120; ++k) {
    bot.process(s.measure(k, rng));
    REQUIRE_FALSE(bot.diverged());
    decided_static += bot.report().decided_static;
    decided_moving += bot.report().decided_moving;
    keyframes += bot.report().keyframe ? 1 : 0;
    // At every frame: a mapped feature was decided static (known points aside), a tracked
    // one moving, and nothing undecided is in the map before its decision.
    for (int id : mappedIds(bot)) REQUIRE(bot.classifier().decision(id) == MotionClass::Static);
    for (const TrackerEstimate& e : bot.trackers().estimates(bot.trackerPose()))
      REQUIRE(bot.classifier().decision(e.id) == MotionClass::Moving);
    if (k == 0) CHECK(mappedIds(bot).empty());  // every new feature starts as a candidate
  }
  const std::vector<int> mapped = mappedIds(bot);
  INFO(mapped.size() << " mapped, " << decided_static << " decided static, " << decided_moving << " moving, "
                     << keyframes << " keyframes, " << bot.trackers().size() << " trackers");
  CHECK(mapped.size() >= 15);  // measured 21
  for (int id = kMoverBase; id < kMoverBase + 3; ++id) {
    INFO("mover " << id);
    CHECK(bot.classifier().decision(id) == MotionClass::Moving);
    CHECK(bot.trackers().tracker(id) != nullptr);
    CHECK_FALSE(bot.slam().hasFeature(id));
  }
  int static_records = 0, moving_records = 0;
  for (const ClassificationRecord& r : bot.classifier().records()) {
    static_records += r.decision == MotionClass::Static ? 1 : 0;
    moving_records += r.decision == MotionClass::Moving ? 1 : 0;
  }
  CHECK(static_records == decided_static);
  CHECK(moving_records == decided_moving);
  CHECK(bot.report().candidates == bot.classifier().pendingCount());
  // Correlated rays: keyframes were taken, at most max_keyframes clones are kept, plus the
  // one clone of the last frame's pose for the trackers' ego-motion (there are trackers).
  CHECK(keyframes > 0);
  REQUIRE(bot.trackers().size() > 0);
  CHECK(bot.slam().poseCloneCount() <= botOptions().max_keyframes + 1);
  // The trackers ride on the SLAM camera of the last frame.
  CHECK(bot.trackerPose().t == bot.slam().camera().T_wc.t);
}

TEST_CASE("MonoSlamBot: static features called moving at about alpha, movers found", "[monoslambot][statistical]") {
  // 10 scenes (seeds 1..10) of 120 frames, alpha 0.01. Static wall points decided moving: a
  // false alarm each with probability about alpha (the SLAM camera's correlated rays;
  // docs/classification.md measures 0.059 at alpha 0.05), tested one-sided against the
  // 0.999 quantile of binomial(decided, 0.01). Movers (rising or falling 0.3 m/s): 30 in
  // all, each must be decided moving within 40 frames of its first sighting (at 29 of 30
  // or better). Measured: 3 false alarms in 598 decisions, movers 30 of 30 by frame 29.
  int decided = 0, false_alarms = 0, movers_found = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = makeScene(seed);
    MonoSlamBot bot = makeBot(s, botOptions());
    Rng rng(seed, 0, "monoslambot noise");
    for (int k = 0; k < 120; ++k) {
      bot.process(s.measure(k, rng));
      REQUIRE_FALSE(bot.diverged());
    }
    for (const ClassificationRecord& r : bot.classifier().records()) {
      if (isMover(r.id)) {
        movers_found += r.decision == MotionClass::Moving && r.decision_frame - r.first_frame <= 40 ? 1 : 0;
        continue;
      }
      if (r.id >= 60) continue;  // the far point: never decided (given up)
      if (r.decision == MotionClass::Undecided) continue;
      ++decided;
      false_alarms += r.decision == MotionClass::Moving ? 1 : 0;
    }
  }
  const boost::math::binomial_distribution<double> null(decided, 0.01);
  const int bound = static_cast<int>(boost::math::quantile(null, 0.999));
  INFO(false_alarms << " false alarms in " << decided << " static decisions (bound " << bound << "); movers found "
                    << movers_found << " of 30");
  CHECK(decided >= 400);
  CHECK(false_alarms <= bound);
  CHECK(movers_found >= 29);
}

TEST_CASE("MonoSlamBot with an oracle: no classifier, routing by the labels", "[monoslambot][unit]") {
  const Scene s = makeScene(2);
  MonoSlamBot bot = makeBot(s, botOptions());
  std::set<int> moving = {kMoverBase, kMoverBase + 1, kMoverBase + 2};
  bot.setOracle([&moving](int id) { return moving.count(id) > 0; });
  Rng rng(2, 0, "monoslambot noise");
  int flipped = -1;
  for (int k = 0; k < 90; ++k) {
    const Frame f = s.measure(k, rng);
    if (k == 60) {
      // A mapped static feature whose label turns to moving: it leaves the map for a tracker
      // in this frame.
      const std::vector<int> mapped = mappedIds(bot);
      REQUIRE_FALSE(mapped.empty());
      for (int id : mapped)
        if (std::any_of(f.features.begin(), f.features.end(), [id](const FeatureMeasurement& m) { return m.id == id; })) {
          flipped = id;
          break;
        }
      REQUIRE(flipped >= 0);
      REQUIRE(bot.trackers().tracker(flipped) == nullptr);
      moving.insert(flipped);
    }
    bot.process(f);
    REQUIRE_FALSE(bot.diverged());
    CHECK(bot.report().keyframe == false);
    CHECK(bot.report().to_trackers == (k == 60 ? 1 : 0));
    if (k == 0) {
      // Labelled moving: a tracker from the first measurement on. Labelled static: straight to
      // the map, without a classification.
      for (int id = kMoverBase; id < kMoverBase + 3; ++id) CHECK(bot.trackers().tracker(id) != nullptr);
      CHECK(mappedIds(bot).size() >= 1);
    }
    if (k == 60) {
      CHECK_FALSE(bot.slam().hasFeature(flipped));
      CHECK(bot.trackers().tracker(flipped) != nullptr);
    }
    for (int id : mappedIds(bot)) REQUIRE(moving.count(id) == 0);
  }
  CHECK(bot.classifier().records().empty());
  CHECK(bot.classifier().pendingCount() == 0);
  // No keyframes without the classifier; the one clone is the last frame's pose, kept for
  // the trackers' ego-motion while there are trackers.
  CHECK(bot.slam().poseCloneCount() == (bot.trackers().size() > 0 ? 1 : 0));
  // Without a classifier static features enter the map from the first frame on (MonoSLAM
  // adds them while fewer than min_matched = 20 are matched).
  CHECK(mappedIds(bot).size() >= 12);
  CHECK(bot.trackers().size() == 4);
}

TEST_CASE("MonoSlamBot: a map feature that starts to move is suspended, re-tested and leaves the map", "[monoslambot][unit]") {
  Scene s = makeScene(3);
  MonoSlamBot bot = makeBot(s, botOptions());
  Rng rng(3, 0, "monoslambot noise");
  const int start = 75;
  int id = -1, suspended_at = -1, moving_at = -1;
  for (int k = 0; k < start + 120 && moving_at < 0; ++k) {
    if (k == start) {
      id = pickMappedFeature(bot);
      REQUIRE(id >= 0);
      ScenePoint* p = s.find(id);
      p->p0 = p->at(k / kRate);
      p->start = k / kRate;
      p->v = Vec3(0, 0, 0.3);  // rises at 0.3 m/s, across the epipolar planes
    }
    bot.process(s.measure(k, rng));
    REQUIRE_FALSE(bot.diverged());
    if (id < 0) continue;
    if (suspended_at < 0 && bot.slam().suspended(id)) {
      suspended_at = k;
      CHECK(bot.report().retested >= 1);
      // The first attempt is closed; the re-test starts at the next observation.
      CHECK(bot.classifier().record(id) == nullptr);
      CHECK(bot.classifier().decision(id) == MotionClass::Undecided);
    } else if (suspended_at >= 0 && bot.slam().hasFeature(id)) {
      // Still in the state while it is re-tested, as a candidate of attempt 1.
      CHECK(bot.slam().suspended(id));
      const ClassificationRecord* rec = bot.classifier().record(id);
      REQUIRE(rec);
      CHECK(rec->attempt == 1);
      CHECK(rec->cause == "inconsistent");
    }
    if (suspended_at >= 0 && !bot.slam().hasFeature(id)) moving_at = k;
  }
  INFO("feature " << id << ": moving from frame " << start << ", suspended at " << suspended_at << ", left the map at "
                  << moving_at);
  REQUIRE(suspended_at >= 0);
  REQUIRE(moving_at >= 0);
  CHECK(suspended_at - start <= 30);
  CHECK_FALSE(bot.slam().retired(id));  // taken out by the re-test, not deleted for failed matches
  const ClassificationRecord* rec = bot.classifier().record(id);
  REQUIRE(rec);
  CHECK(rec->decision == MotionClass::Moving);
  CHECK(rec->decision_frame == moving_at);
  CHECK(bot.trackers().tracker(id) != nullptr);
  CHECK_FALSE(bot.discarded(id));
}

TEST_CASE("MonoSlamBot: a map feature flagged for a transient and found static again is resumed", "[monoslambot][unit]") {
  // A 4 px bias on one map feature's pixels (a bad match, say) until the consistency watch
  // suspends it; the re-test sees the true pixels again, decides static, and the feature
  // returns to the map with its block (never left the state).
  Scene s = makeScene(4);
  MonoSlamBot bot = makeBot(s, botOptions());
  Rng rng(4, 0, "monoslambot noise");
  int id = -1, suspended_at = -1, resumed_at = -1;
  s.edit = [&](Frame& f) {
    if (id < 0 || suspended_at >= 0) return;
    for (FeatureMeasurement& m : f.features)
      if (m.id == id) m.uv.x() += 4.0;
  };
  for (int k = 0; k < 75 + 150 && resumed_at < 0; ++k) {
    if (k == 75) {
      id = pickMappedFeature(bot);
      REQUIRE(id >= 0);
    }
    bot.process(s.measure(k, rng));
    REQUIRE_FALSE(bot.diverged());
    if (id < 0) continue;
    REQUIRE(bot.slam().hasFeature(id));
    if (suspended_at < 0 && bot.slam().suspended(id)) suspended_at = k;
    if (suspended_at >= 0 && !bot.slam().suspended(id)) resumed_at = k;
  }
  INFO("feature " << id << ": biased from frame 75, suspended at " << suspended_at << ", resumed at " << resumed_at);
  REQUIRE(suspended_at >= 0);
  REQUIRE(resumed_at >= 0);
  const ClassificationRecord* rec = bot.classifier().record(id);
  REQUIRE(rec);
  CHECK(rec->attempt == 1);
  CHECK(rec->decision == MotionClass::Static);
  CHECK(rec->decision_frame == resumed_at);
  const std::vector<int> mapped = mappedIds(bot);
  CHECK(std::count(mapped.begin(), mapped.end(), id) == 1);
  CHECK(bot.trackers().tracker(id) == nullptr);
}

TEST_CASE("MonoSlamBot: a suspended feature whose re-test stalls leaves the map after max_suspended_frames", "[monoslambot][unit]") {
  Scene s = makeScene(5);
  MonoSlamBotOptions o = botOptions();
  o.max_suspended_frames = 12;
  MonoSlamBot bot = makeBot(s, o);
  Rng rng(5, 0, "monoslambot noise");
  int id = -1, suspended_at = -1, removed_at = -1;
  s.edit = [&](Frame& f) {
    if (id < 0) return;
    for (auto it = f.features.begin(); it != f.features.end(); ++it)
      if (it->id == id) {
        if (suspended_at >= 0) {
          f.features.erase(it);  // out of view once suspended: the re-test gets no rays
        } else {
          it->uv.x() += 4.0;  // biased until suspended
        }
        break;
      }
  };
  for (int k = 0; k < 75 + 80 && removed_at < 0; ++k) {
    if (k == 75) id = pickMappedFeature(bot);
    bot.process(s.measure(k, rng));
    REQUIRE_FALSE(bot.diverged());
    if (id < 0) continue;
    if (suspended_at < 0 && bot.slam().suspended(id)) suspended_at = k;
    if (suspended_at >= 0 && !bot.slam().hasFeature(id)) removed_at = k;
  }
  REQUIRE(suspended_at >= 0);
  REQUIRE(removed_at >= 0);
  CHECK(removed_at - suspended_at == o.max_suspended_frames);
  CHECK_FALSE(bot.slam().retired(id));
  // No observation since the suspension: the re-test never started, and the feature is not
  // discarded (it may be initialised again when seen).
  CHECK(bot.classifier().record(id) == nullptr);
  CHECK_FALSE(bot.discarded(id));
}

TEST_CASE("MonoSlamBot::discarded: deleted map features, deleted trackers, given-up classifications", "[monoslambot][unit]") {
  Scene s = makeScene(6);
  // A static point that appears only from frame 115 on: a pending candidate at the end (a
  // decision takes three rays 2 deg apart, about 25 frames here).
  s.points.push_back({800, Vec3(1.5, 4.6, 1.4)});
  MonoSlamBot bot = makeBot(s, botOptions());  // given up for good (reopen_on_parallax off; re-opening is below)
  Rng rng(6, 0, "monoslambot noise");
  int hidden_map = -1, hidden_from = -1;
  const int hidden_mover = kMoverBase + 1;
  s.edit = [&](Frame& f) {
    f.features.erase(std::remove_if(f.features.begin(), f.features.end(),
                                    [&](const FeatureMeasurement& m) {
                                      return (m.id == 800 && f.index < 115) || (m.id == hidden_mover && f.index >= 60) ||
                                             (m.id == hidden_map && hidden_from >= 0 && f.index >= hidden_from);
                                    }),
                     f.features.end());
  };
  for (int k = 0; k < 130; ++k) {
    if (k == 70) {
      // The newest mapped feature (fewest matches, so its match ratio falls fastest) stops
      // being measured while it is predicted in view: MonoSLAM deletes it for failed matches.
      int newest = -1;
      for (const LandmarkEstimate& l : bot.slam().landmarks())
        if (!l.known && (newest < 0 || l.first_frame > newest)) newest = l.first_frame, hidden_map = l.id;
      REQUIRE(hidden_map >= 0);
      hidden_from = k;
      CHECK_FALSE(bot.discarded(hidden_map));
    }
    if (k == 59) {
      REQUIRE(bot.trackers().tracker(hidden_mover) != nullptr);
      CHECK_FALSE(bot.discarded(hidden_mover));
    }
    bot.process(s.measure(k, rng));
    REQUIRE_FALSE(bot.diverged());
  }
  // Deleted for failed matches.
  CHECK(bot.slam().retired(hidden_map));
  CHECK(bot.discarded(hidden_map));
  // Tracker deleted after delete_after_misses frames without a measurement.
  CHECK(bot.trackers().retired(hidden_mover));
  CHECK(bot.discarded(hidden_mover));
  // Given up: the far point's rays never turned by min_parallax_deg within max_frames.
  const ClassificationRecord* far = bot.classifier().record(kFarId);
  REQUIRE(far);
  CHECK(far->given_up);
  CHECK(far->decision == MotionClass::Undecided);
  CHECK(bot.discarded(kFarId));
  // Not discarded: mapped, tracked, pending, known and never seen features.
  const std::vector<int> mapped = mappedIds(bot);
  REQUIRE_FALSE(mapped.empty());
  CHECK_FALSE(bot.discarded(mapped.front()));
  CHECK_FALSE(bot.discarded(kMoverBase));
  REQUIRE(bot.classifier().record(800));
  CHECK(bot.classifier().record(800)->pending());
  CHECK_FALSE(bot.discarded(800));
  CHECK_FALSE(bot.discarded(kKnownBase));
  CHECK_FALSE(bot.discarded(4242));
}

TEST_CASE("MonoSlamBot: a given-up candidate waits for parallax, not discarded, and is re-opened by it", "[monoslambot][unit]") {
  // The far point (300 m) is given up after max_frames; with the re-open rule on its track
  // is kept (not discarded) for a later attempt. Its ray turns 0.08 deg/s,
  // too little for the rule in 130 frames; a point that comes near is re-opened: id 801 at
  // 40 m, whose ray turns 4 deg (two rays' worth) within a few seconds once the camera speeds
  // up to 3 m/s past it (the scene's camera moves at 0.4 m/s, so here the point moves
  // instead: -3 m/s along x from 4.5 s on, which the test cannot tell from parallax).
  Scene s = makeScene(6);
  s.points.push_back({801, Vec3(6.0, 40.0, 1.5), Vec3(-3.0, 0.0, 0.0), 4.5});
  MonoSlamBotOptions o = botOptions();
  o.classifier.reopen_on_parallax = true;
  MonoSlamBot bot = makeBot(s, o);
  Rng rng(6, 0, "monoslambot noise");
  int reopened = 0, gave_up_far = -1;
  for (int k = 0; k < 260; ++k) {
    bot.process(s.measure(k, rng));
    REQUIRE_FALSE(bot.diverged());
    reopened += bot.report().reopened;
    const ClassificationRecord* far = bot.classifier().record(kFarId);
    if (far && far->given_up && gave_up_far < 0) gave_up_far = k;
  }
  REQUIRE(gave_up_far > 0);
  const ClassificationRecord* far = bot.classifier().record(kFarId);
  REQUIRE(far);
  CHECK(far->attempt == 0);  // never enough new parallax
  CHECK_FALSE(bot.discarded(kFarId));
  // 801 was given up (first attempt) and classified again with cause "parallax".
  int attempts_801 = 0;
  bool reopened_801 = false;
  for (const ClassificationRecord& r : bot.classifier().records())
    if (r.id == 801) ++attempts_801, reopened_801 = reopened_801 || r.cause == "parallax";
  INFO("records of 801: " << attempts_801 << ", re-opened in all " << reopened);
  CHECK(attempts_801 >= 2);
  CHECK(reopened_801);
  CHECK(reopened >= 1);
}

TEST_CASE("egoMotionFromEstimates: the relative motion of two poses and the rates' covariance over dt", "[monoslambot][unit]") {
  Rng rng(7);
  CameraEstimate a, b;
  a.t = 2.0;
  b.t = 2.0 + 1.0 / 30.0;
  a.T_wc = SE3{so3Exp(Vec3(0.3, -1.1, 0.7)), Vec3(1.0, -0.5, 1.5)};
  a.v_w = Vec3(0.4, 0.1, -0.05);
  a.omega_c = Vec3(0.2, -0.1, 0.3);
  Eigen::Matrix<double, 6, 6> A;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) A(i, j) = rng.normal();
  a.P_rates = 0.01 * (A * A.transpose() + 0.1 * Mat6::Identity());  // correlated v and omega
  // b: the constant-velocity motion of a over dt (plus an arbitrary pose covariance, unused).
  const double dt = b.t - a.t;
  auto moved = [&](const Vec6& rates) {
    return SE3{a.T_wc.R * so3Exp(rates.tail<3>() * dt), a.T_wc.t + rates.head<3>() * dt};
  };
  Vec6 rates;
  rates << a.v_w, a.omega_c;
  b.T_wc = moved(rates);
  b.P_pose = Mat6::Identity();
  const EgoMotion m = egoMotionFromEstimates(a, b);
  // The motion maps a's camera coordinates to b's: p_b = R p_a + T, the same point as
  // T_wc(b)^-1 T_wc(a) p_a.
  CHECK(m.dt == dt);
  for (const Vec3& p_a : {Vec3(0.5, -0.2, 4.0), Vec3(-3.0, 1.0, 0.2)}) {
    const Vec3 p_b = inverse(b.T_wc).R * (a.T_wc.R * p_a + a.T_wc.t) + inverse(b.T_wc).t;
    CHECK((m.R * p_a + m.T - p_b).norm() < 1e-12);
  }
  // Covariance: the ego-motion [T ; Log R] as a function of the rates, differentiated
  // numerically through two poses, maps P_rates. egoMotionFromEstimates keeps the first order
  // in dt: it takes dT/dv = -dt R_a^T for -dt R_b^T and drops dT/domega = -dt^2 [R_a^T v]x,
  // relative errors of dt |omega| = 1.2% and dt |v| = 1.4% here; dtheta/domega = -dt I is exact.
  auto egoOfRates = [&](const Vec6& r) {
    const EgoMotion e = egoMotionBetween(a.T_wc, moved(r), dt);
    Vec6 y;
    y << e.T, so3Log(e.R);
    return y;
  };
  const Eigen::MatrixXd J = numericJacobian(egoOfRates, rates);
  const Mat6 cov_numeric = J * a.P_rates * J.transpose();
  INFO("analytic\n" << m.cov << "\nnumeric\n" << cov_numeric);
  CHECK((m.cov - cov_numeric).cwiseAbs().maxCoeff() < 0.05 * cov_numeric.cwiseAbs().maxCoeff());
  // What the first order gets wrong is small against what a wrong frame would: the same map
  // with the translation block in world axes (no R_cw) is far off.
  Mat6 J_world = Mat6::Zero();
  J_world.topLeftCorner<3, 3>() = -dt * Mat3::Identity();
  J_world.bottomRightCorner<3, 3>() = -dt * Mat3::Identity();
  const Mat6 cov_world = J_world * a.P_rates * J_world.transpose();
  CHECK((cov_world - cov_numeric).cwiseAbs().maxCoeff() > 0.1 * cov_numeric.cwiseAbs().maxCoeff());
  // And the pose covariance of the estimates does not enter.
  CameraEstimate b2 = b;
  b2.P_pose = 100.0 * Mat6::Identity();
  CHECK(egoMotionFromEstimates(a, b2).cov == m.cov);
}

TEST_CASE("MonoSlamBot: two runs of the same frames are bit-identical", "[monoslambot][unit]") {
  auto run = [](std::vector<double>* out) {
    const Scene s = makeScene(8);
    MonoSlamBot bot = makeBot(s, botOptions());
    Rng rng(8, 0, "monoslambot noise");
    for (int k = 0; k < 100; ++k) bot.process(s.measure(k, rng));
    const EkfState& st = bot.slam().state();
    out->assign(st.x().data(), st.x().data() + st.x().size());
    for (int j = 0; j < st.dim(); ++j)
      for (int i = 0; i < st.dim(); ++i) out->push_back(st.P()(i, j));
    for (const TrackerEstimate& e : bot.trackers().estimates(bot.trackerPose())) {
      out->push_back(e.id);
      for (int i = 0; i < 7; ++i) out->push_back(e.x(i));
    }
    for (const ClassificationRecord& r : bot.classifier().records()) {
      out->push_back(r.id);
      out->push_back(r.attempt);
      out->push_back(static_cast<double>(r.decision));
      out->push_back(r.decision_frame);
      out->push_back(r.T);
    }
    for (int i = 0; i < 6; ++i) out->push_back(bot.lastEgoMotion().cov(i, i));
  };
  std::vector<double> a, b;
  run(&a);
  run(&b);
  REQUIRE(a.size() == b.size());
  CHECK(a.size() > 1000);
  // Bitwise equal (NaN statistics of undecided records compare equal as bit patterns too).
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
