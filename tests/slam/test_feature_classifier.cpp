// Tests of slam/classify: the classifier's decisions on simulated rays. A camera translates
// along the world x axis (0.5 m/s, 30 Hz, looking along +z) past points 3-8 m away; each
// point is observed with 1 px noise until the classifier decides. Calibration (a static point
// is called moving with probability alpha, checked against the exact binomial interval),
// power against a point moving across the epipolar planes, the two blind spots (motion parallel
// to the camera for the ray bundle; motion inside the epipolar plane for the epipolar test),
// no parallax under pure rotation, and re-tests.
#include <boost/math/distributions/binomial.hpp>
#include <catch2/catch.hpp>
#include <cmath>

#include "slam/classify/feature_classifier.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/util/rng.hpp"

using namespace slam;

namespace {

Pinhole camera() {
  Pinhole c;
  c.fx = c.fy = 500.0;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  return c;
}

struct Outcome {
  int n = 0, static_ = 0, moving = 0, undecided = 0;
  double rate(int k) const { return n ? static_cast<double>(k) / n : NAN; }
};

enum class Motion { Static, Across, Parallel, Radial };

// N independent features, each with its own point, observed from a camera that translates
// along +x (plus an optional rotation about the optical axis) until decided.
Outcome simulate(Motion motion, ClassifierOptions o, int N, std::uint64_t seed, bool rotation_only = false) {
  const Pinhole cam = camera();
  Rng rng(seed);
  Outcome out;
  for (int k = 0; k < N; ++k) {
    FeatureClassifier c(cam, o);
    const Vec3 p0(rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0), rng.uniform(3.0, 8.0));
    Vec3 u = Vec3::Zero();
    if (motion == Motion::Across) u = Vec3(0, 0.3, 0);         // leaves the epipolar planes
    if (motion == Motion::Parallel) u = Vec3(0.25, 0, 0);      // alongside the camera: rays meet
    if (motion == Motion::Radial) u = 0.4 * Vec3(0, p0.y(), p0.z()).normalized();  // inside the epipolar plane
    const double dt = 1.0 / 30.0;
    const ClassificationRecord* rec = nullptr;
    for (int f = 0; f < 400; ++f) {
      const double t = f * dt;
      SE3 T_wc;
      if (rotation_only) {
        T_wc.R = so3Exp(Vec3(0, 0.3 * t, 0));
      } else {
        T_wc.t = Vec3(-0.8 + 0.5 * t, 0, 0);
      }
      const Vec3 p = p0 + u * t;
      const Vec3 p_c = T_wc.R.transpose() * (p - T_wc.t);
      if (p_c.z() <= 0.1) break;
      Eigen::Vector2d uv = project(cam, p_c) + Eigen::Vector2d(rng.normal(), rng.normal());
      rec = &c.observe(k, f, T_wc, Mat6::Zero(), uv, 1.0);
      if (!rec->pending()) break;
    }
    ++out.n;
    if (!rec || rec->decision == MotionClass::Undecided) ++out.undecided;
    else if (rec->decision == MotionClass::Static) ++out.static_;
    else ++out.moving;
  }
  return out;
}

// Two-sided interval of a binomial count (probability 0.999 under the null).
std::pair<int, int> binomialBand(int n, double p) {
  const boost::math::binomial_distribution<double> b(n, p);
  return {static_cast<int>(boost::math::quantile(b, 0.0005)), static_cast<int>(boost::math::quantile(b, 0.9995))};
}

}  // namespace

TEST_CASE("ray bundle: false-alarm rate on static points equals alpha (known camera)", "[classify][statistical]") {
  // Test size: 0.001 (two-sided binomial band), 1500 points, seed 11; rays: 3 and 5.
  for (int rays : {3, 5}) {
    ClassifierOptions o;
    o.alpha = 0.05;
    o.rays = rays;
    o.min_parallax_deg = 1.5;
    const Outcome r = simulate(Motion::Static, o, 1500, 11 + rays);
    INFO("rays " << rays << ": " << r.moving << " alarms of " << r.static_ + r.moving << " decided, " << r.undecided
                 << " undecided");
    CHECK(r.undecided < r.n / 50);
    const auto band = binomialBand(r.static_ + r.moving, o.alpha);
    CHECK(r.moving >= band.first);
    CHECK(r.moving <= band.second);
  }
}

TEST_CASE("epipolar baseline: false-alarm rate on static points equals alpha (known camera)", "[classify][statistical]") {
  // Test size 0.001, 1500 points, seed 21.
  ClassifierOptions o;
  o.method = ClassifierOptions::Method::Epipolar;
  o.alpha = 0.05;
  o.min_parallax_deg = 1.5;
  const Outcome r = simulate(Motion::Static, o, 1500, 21);
  INFO(r.moving << " alarms of " << r.static_ + r.moving);
  const auto band = binomialBand(r.static_ + r.moving, o.alpha);
  CHECK(r.moving >= band.first);
  CHECK(r.moving <= band.second);
}

TEST_CASE("both tests detect motion across the epipolar planes", "[classify]") {
  // 0.3 m/s vertical motion at 3-8 m: over the 1.5 deg parallax steps (5-14 cm of camera
  // travel) the point leaves its epipolar plane by 3-8 cm, tens of pixels.
  ClassifierOptions o;
  o.alpha = 0.01;
  o.min_parallax_deg = 1.5;
  const Outcome bundle = simulate(Motion::Across, o, 300, 31);
  CHECK(bundle.moving >= 297);
  o.method = ClassifierOptions::Method::Epipolar;
  const Outcome epi = simulate(Motion::Across, o, 300, 32);
  CHECK(epi.moving >= 297);
}

TEST_CASE("blind spots: the ray bundle misses motion alongside the camera, the epipolar test motion in the epipolar plane",
          "[classify][statistical]") {
  ClassifierOptions o;
  o.alpha = 0.05;
  o.min_parallax_deg = 1.5;
  // Parallel to the camera at half its speed: p(t) = k c(t) + (1 - k) Q lies on the ray from
  // c(t) to a fixed point Q, so every ray passes through Q and the bundle test sees a static
  // point: alarms at the rate alpha (test size 0.001, 800 points, seed 41).
  const Outcome parallel = simulate(Motion::Parallel, o, 800, 41);
  const auto band = binomialBand(parallel.static_ + parallel.moving, o.alpha);
  CHECK(parallel.moving >= band.first);
  CHECK(parallel.moving <= band.second);
  // Radially away from the camera's path at 0.4 m/s: the rays stay in one epipolar plane, so
  // two views agree (the epipolar test alarms at alpha). The rays of a camera and a point that
  // both move linearly in one plane are the tangents of a conic, so they only nearly meet;
  // the bundle sees it once the rays span enough parallax: 3 rays 1.5 deg apart catch 7% of
  // these points, 4 rays 5 deg apart all of them (measured 300 of 300, seed 42).
  o.rays = 4;
  o.min_parallax_deg = 5.0;
  o.max_frames = 300;
  const Outcome radial_bundle = simulate(Motion::Radial, o, 300, 42);
  CHECK(radial_bundle.moving >= 290);
  o.rays = 3;
  o.min_parallax_deg = 1.5;
  o.method = ClassifierOptions::Method::Epipolar;
  const Outcome radial_epi = simulate(Motion::Radial, o, 800, 43);
  const auto band_e = binomialBand(radial_epi.static_ + radial_epi.moving, o.alpha);
  CHECK(radial_epi.moving >= band_e.first);
  CHECK(radial_epi.moving <= band_e.second);
}

TEST_CASE("pure rotation gives no parallax: undecided after max_frames", "[classify]") {
  ClassifierOptions o;
  o.max_frames = 60;
  const Outcome r = simulate(Motion::Static, o, 20, 51, /*rotation_only=*/true);
  CHECK(r.undecided == 20);
}

TEST_CASE("classifier records: decisions are kept, re-tests start a new attempt", "[classify][unit]") {
  const Pinhole cam = camera();
  ClassifierOptions o;
  o.min_parallax_deg = 1.0;
  FeatureClassifier c(cam, o);
  const Vec3 p(0.2, 0.1, 4.0);
  int decided_at = -1;
  for (int f = 0; f < 200 && decided_at < 0; ++f) {
    SE3 T;
    T.t = Vec3(0.01 * f, 0, 0);
    const ClassificationRecord& r = c.observe(7, f, T, Mat6::Zero(), project(cam, T.R.transpose() * (p - T.t)), 1.0);
    if (!r.pending()) decided_at = f;
  }
  REQUIRE(decided_at > 0);
  const ClassificationRecord* r = c.record(7);
  REQUIRE(r);
  CHECK(r->decision == MotionClass::Static);  // noise-free rays of a static point: T ~ 0
  CHECK(r->T < 1e-6);
  CHECK(r->dof == 3);
  CHECK(r->rays == 3);
  CHECK(r->parallax_deg >= 2.0);
  CHECK(r->decision_frame - r->first_frame == decided_at);
  CHECK(c.pendingCount() == 0);
  c.restart(7);
  CHECK(c.record(7) == nullptr);
  CHECK(c.decision(7) == MotionClass::Undecided);
  SE3 T;
  c.observe(7, 300, T, Mat6::Zero(), project(cam, p), 1.0);
  REQUIRE(c.record(7));
  CHECK(c.record(7)->attempt == 1);
  CHECK(c.record(7)->first_frame == 300);
  const auto all = c.records();
  REQUIRE(all.size() == 2);
  CHECK(all[0].attempt == 0);
  CHECK(all[0].decision == MotionClass::Static);
  CHECK(all[1].attempt == 1);
  CHECK(all[1].pending());
}

TEST_CASE("re-open rule: a point given up far ahead of a forward-moving camera is tried again once its ray has turned by the parallax a decision needs",
          "[classify][unit]") {
  // The camera moves forward (along its optical axis, world +z) at 1 m/s, 30 Hz; a static
  // point 1.5 m off the axis starts 25 m ahead. Its ray turns by about 1.5 / z^2 rad per metre:
  // 0.5 deg in the first 90 frames, so the first attempt is given up. Noise-free pixels, so
  // the turn since the give-up is the true one, computed here from the geometry.
  const Pinhole cam = camera();
  const Vec3 p(1.5, 0.0, 27.0);
  auto pose = [](int f) {
    SE3 T;
    T.t = Vec3(0, 0, 2.0 + f / 30.0);
    return T;
  };
  auto pixel = [&](int f) { return Eigen::Vector2d(project(cam, p - pose(f).t)); };
  auto ray = [&](int f) { return Vec3((p - pose(f).t).normalized()); };

  SECTION("parallax rule: re-opened at the first frame whose turn reaches (rays - 1) x min_parallax_deg") {
    ClassifierOptions o;  // rays 3, min_parallax_deg 2
    o.reopen_on_parallax = true;
    o.min_baseline = 0.3;
    FeatureClassifier c(cam, o);
    REQUIRE(c.reopens());
    int f = 0, gave_up = -1;
    for (; f < 200 && gave_up < 0; ++f)
      if (c.observe(3, f, pose(f), Mat6::Zero(), pixel(f), 1.0).given_up) gave_up = f;
    REQUIRE(gave_up == o.max_frames);
    CHECK(c.record(3)->reason == "parallax");
    const Vec3 d0 = ray(gave_up);
    int reopened = -1, expected = -1;
    for (; f < 600 && reopened < 0; ++f) {
      const double turn_deg = std::acos(std::min(1.0, d0.dot(ray(f)))) * 180.0 / M_PI;
      if (expected < 0 && turn_deg >= 2 * o.min_parallax_deg) expected = f;
      if (c.reopenIfDue(3, f, pose(f), pixel(f))) reopened = f;
    }
    REQUIRE(expected > 0);
    CHECK(reopened == expected);
    CHECK(c.record(3) == nullptr);  // closed, as by restart()
    // Classified again from the next observation on; with the parallax of the nearer point
    // the second or a later attempt decides it static before it leaves the view.
    MotionClass decision = MotionClass::Undecided;
    int attempts = 1;
    for (; f < 900 && pose(f).t.z() < p.z() - 2.5; ++f) {  // in the image down to 2.34 m
      if (c.reopenIfDue(3, f, pose(f), pixel(f))) ++attempts;
      const ClassificationRecord& r = c.observe(3, f, pose(f), Mat6::Zero(), pixel(f), 1.0);
      if (r.decision != MotionClass::Undecided) {
        decision = r.decision;
        CHECK(r.attempt == attempts);
        CHECK(r.cause == "parallax");
        break;
      }
    }
    CHECK(decision == MotionClass::Static);
    const auto all = c.records();
    REQUIRE(all.size() == static_cast<std::size_t>(attempts + 1));
    CHECK(all.front().given_up);
  }

  SECTION("wait rule alone: re-opened reopen_after_frames after the give-up; both off: never") {
    ClassifierOptions o;
    o.reopen_on_parallax = false;
    o.reopen_after_frames = 30;
    FeatureClassifier c(cam, o);
    ClassifierOptions off = o;
    off.reopen_after_frames = 0;
    FeatureClassifier never(cam, off);
    CHECK_FALSE(never.reopens());
    int f = 0;
    for (; f <= o.max_frames; ++f) {
      c.observe(3, f, pose(f), Mat6::Zero(), pixel(f), 1.0);
      never.observe(3, f, pose(f), Mat6::Zero(), pixel(f), 1.0);
    }
    REQUIRE(c.record(3)->given_up);
    const int gave_up = c.record(3)->decision_frame;
    int reopened = -1;
    for (; f < 400 && reopened < 0; ++f) {
      CHECK_FALSE(never.reopenIfDue(3, f, pose(f), pixel(f)));
      if (c.reopenIfDue(3, f, pose(f), pixel(f))) reopened = f;
    }
    CHECK(reopened == gave_up + 30);
    c.observe(3, reopened + 1, pose(reopened + 1), Mat6::Zero(), pixel(reopened + 1), 1.0);
    REQUIRE(c.record(3));
    CHECK(c.record(3)->attempt == 1);
    CHECK(c.record(3)->cause == "wait");
    // A pending or decided record is never re-opened.
    CHECK_FALSE(c.reopenIfDue(3, reopened + 200, pose(reopened + 1), pixel(reopened + 1)));
  }
}
