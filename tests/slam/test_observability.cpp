// Tests of slam/observability: the pseudo-linear model against the tracker's nonlinear model
// and against world geometry; the rank of the observability matrix along noise-free
// trajectories written out here (30 Hz camera poses and target positions); the QR
// accumulator against an SVD of the explicitly stacked matrix; and the posterior
// Cramér-Rao bound against a covariance-form recursion, a numeric prior, sampling and a
// Monte Carlo EKF. Figures quoted in comments were measured with this file (Release build).
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/observability/observability.hpp"
#include "slam/observability/pcrb.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;
using Vec2 = Eigen::Vector2d;

namespace {

const double kPi = std::acos(-1.0);
constexpr double kDt = 1.0 / 30.0;

// Camera looking along world +y (camera z), camera x = world x, camera y = world -z (down).
Mat3 lookingAlongY() {
  Mat3 R;
  R.col(0) = Vec3::UnitX();
  R.col(1) = -Vec3::UnitZ();
  R.col(2) = Vec3::UnitY();
  return R;
}

// The motion from pose a to pose b as it acts on coordinates, written out from its
// definition (p_b = R p_a + T) so that nothing here depends on slam/bot's implementation.
EgoMotion egoBetween(const SE3& T_wc_a, const SE3& T_wc_b, double dt) {
  EgoMotion m;
  m.R = T_wc_b.R.transpose() * T_wc_a.R;
  m.T = T_wc_b.R.transpose() * (T_wc_a.t - T_wc_b.t);
  m.dt = dt;
  return m;
}

// A noise-free track: camera pose and target position at each frame (30 Hz), the target
// moving at constant world velocity v_w.
struct Track {
  std::vector<SE3> T_wc;
  std::vector<Vec3> p_w;
  Vec3 v_w = Vec3::Zero();
  Vec3 pc(int k) const { return T_wc[k].R.transpose() * (p_w[k] - T_wc[k].t); }
  Vec3 vc(int k) const { return T_wc[k].R.transpose() * v_w; }
  Vec2 bearing(int k) const {
    const Vec3 p = pc(k);
    return p.head<2>() / p.z();
  }
  int frames() const { return static_cast<int>(T_wc.size()); }
};

// Hand-shake: sums of sinusoids at several frequencies (0.9 to 6.1 Hz), each axis peaking at
// about `amp`, [m] for the translation, [rad] for the rotation (a rotation vector).
Vec3 shakeTranslation(double t, double amp) {
  const double w = 2.0 * kPi;
  return amp * Vec3(0.6 * std::sin(w * 1.3 * t + 0.4) + 0.4 * std::sin(w * 4.7 * t + 2.0),
                    0.7 * std::sin(w * 2.9 * t + 1.1) + 0.3 * std::sin(w * 6.1 * t + 0.2),
                    0.5 * std::sin(w * 0.9 * t + 2.6) + 0.5 * std::sin(w * 3.7 * t + 0.9));
}
Vec3 shakeRotation(double t, double amp) {
  const double w = 2.0 * kPi;
  return amp * Vec3(0.7 * std::sin(w * 1.7 * t + 0.3) + 0.3 * std::sin(w * 5.3 * t + 1.4),
                    0.6 * std::sin(w * 3.1 * t + 0.5) + 0.4 * std::sin(w * 0.9 * t + 2.2),
                    0.5 * std::sin(w * 2.3 * t + 1.3) + 0.5 * std::sin(w * 4.1 * t + 0.1));
}

// The target of every rank case: 4 m ahead of the camera's start, 0.4 m right, 0.3 m below
// the optical axis, walking at 0.6 m/s across and 0.05 m/s away.
const Vec3 kTargetStart(0.4, 4.0, 1.2);
const Vec3 kTargetVelocity(0.6, 0.05, 0.0);
const Vec3 kCameraStart(0.0, 0.0, 1.5);

// Builds a track from a camera pose as a function of time and the target's start and velocity.
Track makeTrack(int frames, const std::function<SE3(double)>& pose, const Vec3& target_start = kTargetStart,
                const Vec3& target_velocity = kTargetVelocity) {
  Track tr;
  tr.v_w = target_velocity;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kDt;
    tr.T_wc.push_back(pose(t));
    tr.p_w.push_back(target_start + target_velocity * t);
    REQUIRE(tr.pc(k).z() > 0.5);  // in front of the camera all along
  }
  return tr;
}

// Camera at constant velocity 0.5 m/s along world x, optionally shaken.
Track cvCamera(int frames, double shake_m = 0.0, double shake_rad = 0.0) {
  return makeTrack(frames, [=](double t) {
    SE3 T;
    T.R = lookingAlongY() * so3Exp(shakeRotation(t, shake_rad));
    T.t = kCameraStart + Vec3(0.5 * t, 0.0, 0.0) + shakeTranslation(t, shake_m);
    return T;
  });
}

// Camera held still (no base motion) with full hand-shake.
Track stillShakenCamera(int frames, double shake_m, double shake_rad) {
  return makeTrack(frames, [=](double t) {
    SE3 T;
    T.R = lookingAlongY() * so3Exp(shakeRotation(t, shake_rad));
    T.t = kCameraStart + shakeTranslation(t, shake_m);
    return T;
  });
}

// Camera accelerating from 0.5 m/s at 0.2 m/s^2 along world x.
Track acceleratingCamera(int frames) {
  return makeTrack(frames, [](double t) {
    SE3 T;
    T.R = lookingAlongY();
    T.t = kCameraStart + Vec3(0.5 * t + 0.1 * t * t, 0.0, 0.0);
    return T;
  });
}

// Camera moving sideways (along its own x axis) on a circle of radius 10 m at 0.5 m/s, its
// orientation turning with the direction of travel (0.05 rad/s, left).
Track turningCamera(int frames) {
  return makeTrack(frames, [](double t) {
    const double r = 10.0;
    const double a = 0.5 * t / r;
    SE3 T;
    T.R = rotZ(a) * lookingAlongY();
    T.t = kCameraStart + Vec3(r * std::sin(a), r * (1.0 - std::cos(a)), 0.0);
    return T;
  });
}

// Feeds the track's motions and bearings into an accumulator; `each` sees the report after
// every bearing (reference = true s_0).
ObservabilityReport accumulate(const Track& tr, const std::function<void(const ObservabilityReport&)>& each = {},
                               const ObservabilityOptions& options = {}) {
  ObservabilityAccumulator acc(options);
  const Vec7 s0 = pseudoLinearState(tr.pc(0), tr.vc(0));
  for (int k = 0; k < tr.frames(); ++k) {
    if (k > 0) {
      acc.addMotion(egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt));
    }
    acc.addBearing(tr.bearing(k));
    if (each) {
      each(acc.report(&s0));
    }
  }
  return acc.report(&s0);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// 1. The pseudo-linear model against the nonlinear model

TEST_CASE("pseudo-linear rows vanish on the true pseudo-linear state", "[observability][unit]") {
  Rng rng(101);
  for (int i = 0; i < 200; ++i) {
    const Vec3 p(rng.uniform(-5, 5), rng.uniform(-4, 4), rng.uniform(0.2, 30.0));
    const Vec3 v(rng.normal(), rng.normal(), rng.normal());
    const Vec7 s = pseudoLinearState(p, v);
    const Vec2 xy = p.head<2>() / p.z();
    // H s = [X'/Z - x, Y'/Z - y] with X'/Z = x: zero up to one rounding of x.
    CHECK((pseudoLinearRows(xy) * s).norm() <= 4e-16 * (1.0 + xy.norm()));
  }
}

TEST_CASE("the transition maps the true state of one frame to the next, rotating cameras too",
          "[observability][unit]") {
  Rng rng(102);
  for (int i = 0; i < 100; ++i) {
    // Two camera poses one frame apart (turns up to ~0.5 rad per frame, far beyond
    // hand-held) and a target at constant world velocity, all in world coordinates.
    SE3 a;
    SE3 b;
    a.R = lookingAlongY() * so3Exp(Vec3(rng.normal(0, 0.3), rng.normal(0, 0.3), rng.normal(0, 0.3)));
    a.t = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0, 2));
    b.R = a.R * so3Exp(Vec3(rng.normal(0, 0.3), rng.normal(0, 0.3), rng.normal(0, 0.3)));
    b.t = a.t + Vec3(rng.normal(0, 0.2), rng.normal(0, 0.2), rng.normal(0, 0.2));
    const double dt = i % 2 == 0 ? kDt : 0.2;
    const Vec3 v_w(rng.normal(), rng.normal(), rng.normal(0, 0.2));
    const Vec3 p_w_a = a.t + a.R * Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(3, 10));
    const Vec3 p_w_b = p_w_a + v_w * dt;
    const Vec3 pa = a.R.transpose() * (p_w_a - a.t);
    const Vec3 pb = b.R.transpose() * (p_w_b - b.t);
    if (pb.z() < 0.5) {
      continue;
    }
    const Vec7 sa = pseudoLinearState(pa, a.R.transpose() * v_w);
    const Vec7 sb = pseudoLinearState(pb, b.R.transpose() * v_w);
    // F s_a carries w = 1/Z_a, s_b has w = 1/Z_b: equal after the homogeneous rescaling.
    const Vec7 Fs = pseudoLinearTransition(egoBetween(a, b, dt)) * sa;
    CHECK_CLOSE(Fs, (pb.z() / pa.z()) * sb, 1e-14 * sb.norm() * pb.z() / pa.z());
  }
}

TEST_CASE("pseudo-linear rows are the measurement Jacobian times Z'", "[observability][jacobian]") {
  // d(X'/Z', Y'/Z')/dX' = (1/Z') [[1, 0, -x], [0, 1, -y]]: the homogeneous rows are the
  // nonlinear bearing's Jacobian scaled by Z'. Ordinary points, the image border (|x| ~ 0.64
  // for a 640 px wide, f = 500 camera), a point far off-axis, tiny and negative Z' (a tracker
  // state with negative homogeneous scale).
  const std::vector<Vec3> points = {Vec3(0.3, -0.2, 1.0),  Vec3(0.64, 0.48, 1.0), Vec3(-3.0, 2.0, 0.5),
                                    Vec3(1e-3, 2e-3, 1e-2), Vec3(-0.4, 0.9, -2.0), Vec3(0.0, 0.0, 7.0)};
  for (const Vec3& X : points) {
    const auto bearing = [](const Vec3& q) -> Eigen::VectorXd { return Vec2(q.head<2>() / q.z()); };
    const Eigen::MatrixXd numeric = numericJacobian(bearing, X, 1e-6 * std::abs(X.z()));
    const Eigen::Matrix<double, 2, 7> rows = pseudoLinearRows(X.head<2>() / X.z());
    const Eigen::MatrixXd analytic = rows.leftCols<3>() / X.z();
    CHECK_MATRIX_NEAR(analytic, numeric, 1e-7 * analytic.cwiseAbs().maxCoeff());
    CHECK(rows.rightCols<4>().isZero(0.0));
  }
}

TEST_CASE("pseudo-linear state and transition agree with the tracker's model", "[observability][unit]") {
  Rng rng(103);
  for (int i = 0; i < 50; ++i) {
    const Vec3 p(rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(1, 15));
    const Vec3 v(rng.normal(), rng.normal(), rng.normal());
    EgoMotion m;
    m.R = so3Exp(Vec3(rng.normal(0, 0.2), rng.normal(0, 0.2), rng.normal(0, 0.2)));
    m.T = Vec3(rng.normal(0, 0.1), rng.normal(0, 0.1), rng.normal(0, 0.1));
    m.dt = kDt;
    for (double lambda : {1.0, 0.3, -2.0, 1.0 / p.z()}) {
      // A tracker state for p with an arbitrary homogeneous scale: X' = lambda p, w = lambda.
      const Vec3 X = lambda * p;
      const double w = lambda;
      // pseudoLinearState is that state rescaled to Z' = 1, with u = w v.
      Vec7 scaled;
      scaled << X / X.z(), w / X.z(), w * v / X.z();
      CHECK_CLOSE(pseudoLinearState(p, v), scaled, 1e-14 * scaled.norm());

      // The tracker's step (a = 0), written from its header:
      //   X'+ = R (X' + w v dt) + w T,  w+ = w,  v+ = R v.
      const Vec3 X_next = m.R * (X + w * v * m.dt) + w * m.T;
      const double w_next = w;
      const Vec3 v_next = m.R * v;
      Vec7 s;
      s << X, w, w * v;
      Vec7 s_next;
      s_next << X_next, w_next, w_next * v_next;
      CHECK_CLOSE(pseudoLinearTransition(m) * s, s_next, 1e-14 * s_next.norm());
    }
  }
}

// ---------------------------------------------------------------------------------------
// 2. Rank along noise-free trajectories

// Figures of this section (measured, Release, x86-64), sigma_i / sigma_1 of the
// equilibrated O_k, over every window from 4 bearings on:
//   rounding floor (sigma_6 of the rank-5 cases, sigma_7 of all): <= 3.3e-16 at 300
//   frames, <= 1.0e-15 at 1000 frames;
//   weakest observable cases, index sigma_6/sigma_1: constant-velocity camera with 0.5 mm
//   translational shake, target at 4 m: 1.7e-4 after 300 frames, 8.2e-5 after 1000 (1.0 and
//   2.0 mm: 3.4e-4 and 6.8e-4 after 300); accelerating camera after 4 bearings: 5.3e-5;
//   turning camera after 4 bearings: 1.2e-5;
//   null-vector angle to s_0 when rank 6: <= 1.8e-12 rad.
// The default tolerance 1e-10 sits five decades above the floor and five below the weakest
// index; the tests below keep both margins at four decades or more.

namespace {

constexpr double kFloorBound = 1e-14;  // rounding floor must stay below this (measured 1.0e-15)
constexpr double kWeakBound = 1e-6;    // every observable case here must stay above (measured 1.2e-5)
// Wedin's sin-theta bound: the null vector of O + E is within ~ |E| / sigma_6 of the exact
// one, i.e. floor / index <~ 1e-15 / 1.2e-5 ~ 1e-10 here (measured at most 1.8e-12).
constexpr double kAngleBound = 1e-10;

// Largest angle [rad] between the equilibrated null vector and the span of the (equilibrated)
// columns of B: the residual of y_null after projecting onto that span.
double angleToSpan(const ObservabilityReport& r, const Eigen::MatrixXd& B) {
  const Eigen::MatrixXd Y = r.column_norms.asDiagonal() * B;
  Vec7 y = r.null_vector.cwiseProduct(r.column_norms);
  y.normalize();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Y);
  const Eigen::MatrixXd Qb = qr.householderQ() * Eigen::MatrixXd::Identity(7, B.cols());
  const double along = (Qb.transpose() * y).norm();
  const double across = (y - Qb * (Qb.transpose() * y)).norm();
  return std::atan2(across, along);
}

struct RankStats {
  int first_rank6 = -1;
  int min_rank = 7;
  int max_rank = 0;
  double max_sigma6 = 0.0;   // max over windows of sigma_6 / sigma_1
  double min_sigma6 = 1.0;   // min over windows of sigma_6 / sigma_1
  double max_sigma7 = 0.0;   // max over windows of sigma_7 / sigma_1
  double max_angle6 = 0.0;   // max null angle over the rank-6 windows
  ObservabilityReport last;
};

// The report of every window of `min_bearings` bearings or more.
RankStats rankStats(const Track& tr, int min_bearings) {
  RankStats st;
  st.last = accumulate(tr, [&](const ObservabilityReport& r) {
    if (r.bearings < min_bearings) {
      return;
    }
    const double s1 = r.singular_values(0);
    st.min_rank = std::min(st.min_rank, r.rank);
    st.max_rank = std::max(st.max_rank, r.rank);
    st.max_sigma6 = std::max(st.max_sigma6, r.singular_values(5) / s1);
    st.min_sigma6 = std::min(st.min_sigma6, r.singular_values(5) / s1);
    st.max_sigma7 = std::max(st.max_sigma7, r.singular_values(6) / s1);
    if (r.rank == 6) {
      st.max_angle6 = std::max(st.max_angle6, r.null_angle);
      if (st.first_rank6 < 0) {
        st.first_rank6 = r.bearings;
      }
    }
  });
  return st;
}

}  // namespace

TEST_CASE("constant-velocity camera and target give rank 5 in every window", "[observability][unit]") {
  // The camera centre moves linearly, c(t) = c_0 + c t in frame-0 coordinates, so
  // X'_k = R_k0 (X'_0 + (u - w c) t_k): bearings fix X'_0 and u - w c only, and
  // n = [0 0 0 1 c] joins s_0 in the null space. Rotation about the centre (0.5 and 2 degree
  // hand-shake) changes nothing: rotations are known and cancel.
  for (int frames : {300, 1000}) {
    for (double shake_deg : {0.0, 0.5, 2.0}) {
      CAPTURE(frames, shake_deg);
      const Track tr = cvCamera(frames, 0.0, shake_deg * kPi / 180.0);
      const RankStats st = rankStats(tr, 3);
      CHECK(st.min_rank == 5);
      CHECK(st.max_rank == 5);
      CHECK(st.max_sigma6 < kFloorBound);
      CHECK(st.max_sigma7 < kFloorBound);
      // The null vector lies in span{s_0, n} (to the rounding floor over the smallest
      // retained singular value; sigma_5 / sigma_1 is about 1e-3 here).
      Eigen::MatrixXd B(7, 2);
      B.col(0) = pseudoLinearState(tr.pc(0), tr.vc(0));
      B.col(1) << 0.0, 0.0, 0.0, 1.0, tr.T_wc[0].R.transpose() * Vec3(0.5, 0.0, 0.0);
      CHECK(angleToSpan(st.last, B) < kAngleBound);
    }
  }
}

TEST_CASE("a camera that only rotates leaves the inverse depth unobservable", "[observability][unit]") {
  // No translation: T = 0, the w column of O_k is exactly zero (and is left unscaled), and
  // e_w joins s_0 in the null space.
  const Track tr = stillShakenCamera(300, 0.0, 1.0 * kPi / 180.0);
  const RankStats st = rankStats(tr, 3);
  CHECK(st.min_rank == 5);
  CHECK(st.max_rank == 5);
  CHECK(st.last.column_norms(3) == 0.0);
  CHECK(std::abs(st.last.null_vector(3)) > 0.0);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(7, 2);
  B.col(0) = pseudoLinearState(tr.pc(0), tr.vc(0));
  B(3, 1) = 1.0;
  CHECK(angleToSpan(st.last, B) < kAngleBound);
}

TEST_CASE("translational hand-shake on a constant-velocity camera gives rank 6, more so when larger",
          "[observability][unit]") {
  // Shake of 0.5, 1 and 2 mm (sinusoids of 0.9 to 6.1 Hz) on a 0.5 m/s camera, target at 4 m.
  // Rank 6 from 4 bearings on (8 rows), and the index grows with the amplitude: the part of
  // the camera path that a straight line cannot absorb is what separates w from u.
  double previous_index = 0.0;
  for (double amp : {0.5e-3, 1e-3, 2e-3}) {
    CAPTURE(amp);
    const RankStats st = rankStats(cvCamera(300, amp), 4);
    CHECK(st.first_rank6 == 4);
    CHECK(st.min_rank == 6);
    CHECK(st.max_rank == 6);
    CHECK(st.max_sigma7 < kFloorBound);
    CHECK(st.min_sigma6 > kWeakBound);
    CHECK(st.max_angle6 < kAngleBound);
    CHECK(st.last.null_angle < kAngleBound);
    CHECK(st.last.index > 1.5 * previous_index);
    previous_index = st.last.index;
  }
  // The weakest case over a long window: 0.5 mm after 1000 frames (33 s, 16.7 m of base
  // line), index 8.2e-5 measured, still five decades above the tolerance.
  const RankStats weak = rankStats(cvCamera(1000, 0.5e-3), 4);
  CHECK(weak.min_rank == 6);
  CHECK(weak.last.index > kWeakBound);
  CHECK(weak.last.index < 2e-4);
  CHECK(weak.max_sigma7 < kFloorBound);
  CHECK(weak.max_angle6 < kAngleBound);
}

TEST_CASE("a still camera with hand-shake, an accelerating and a turning camera give rank 6",
          "[observability][unit]") {
  struct Case {
    const char* name;
    Track track;
  };
  const Case cases[] = {
      {"still, 0.5 mm and 0.5 deg shake", stillShakenCamera(300, 0.5e-3, 0.5 * kPi / 180.0)},
      {"still, 2 mm and 1 deg shake", stillShakenCamera(300, 2e-3, 1.0 * kPi / 180.0)},
      {"accelerating at 0.2 m/s^2", acceleratingCamera(600)},
      {"turning on a 10 m circle", turningCamera(300)},
  };
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const RankStats st = rankStats(c.track, 4);
    CHECK(st.first_rank6 == 4);
    CHECK(st.min_rank == 6);
    CHECK(st.max_rank == 6);
    CHECK(st.max_sigma7 < kFloorBound);
    CHECK(st.min_sigma6 > kWeakBound);
    CHECK(st.max_angle6 < kAngleBound);
  }
  // Without translation of its own the index of the shaken still camera does not depend on
  // the amplitude (equilibration removes the scale of the w column); measured 5.3e-2.
  const double i_small = rankStats(stillShakenCamera(300, 0.5e-3, 0.5 * kPi / 180.0), 4).last.index;
  const double i_large = rankStats(stillShakenCamera(300, 2e-3, 0.5 * kPi / 180.0), 4).last.index;
  CHECK(std::abs(i_small - i_large) < 1e-3 * i_large);
}

TEST_CASE("few bearings: each adds rank 2 until only s_0 is left in the null space", "[observability][unit]") {
  // Three bearings of an accelerating camera are six equations for the six unknowns of
  // s_0 up to scale; a constant-velocity camera stops at 5 (tested above from 3 bearings).
  const Track tr = acceleratingCamera(5);
  ObservabilityAccumulator acc;
  const ObservabilityReport none = acc.report();
  CHECK(none.bearings == 0);
  CHECK(none.rank == 0);
  CHECK(std::isnan(none.null_angle));
  const int expected[] = {2, 4, 6, 6, 6};
  for (int k = 0; k < tr.frames(); ++k) {
    if (k > 0) {
      acc.addMotion(egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt));
    }
    acc.addBearing(tr.bearing(k));
    CHECK(acc.bearings() == k + 1);
    CHECK(acc.report().rank == expected[k]);
  }
}

// ---------------------------------------------------------------------------------------
// 3. The QR accumulator against the explicit stack

TEST_CASE("the QR accumulator equals an SVD of the explicitly stacked matrix", "[observability][unit]") {
  Rng rng(301);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + trial % 10 * 3;  // 2 to 29 bearings
    const bool consistent = trial % 2 == 0;  // exact bearings of a target (rank <= 6) or noisy
    ObservabilityAccumulator acc;
    Eigen::MatrixXd O(2 * n, 7);
    Mat7 Phi = Mat7::Identity();
    Vec3 p(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(2, 8));
    Vec3 v(rng.normal(), rng.normal(), rng.normal(0, 0.3));
    const Vec7 s0 = pseudoLinearState(p, v);
    for (int k = 0; k < n; ++k) {
      if (k > 0) {
        // One or two motions between bearings (a dropped frame composes two).
        const int motions = rng.bernoulli(0.3) ? 2 : 1;
        for (int j = 0; j < motions; ++j) {
          EgoMotion m;
          m.R = so3Exp(Vec3(rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.05)));
          m.T = Vec3(rng.normal(0, 0.05), rng.normal(0, 0.05), rng.normal(0, 0.05));
          m.dt = kDt;
          acc.addMotion(m);
          Phi = pseudoLinearTransition(m) * Phi;
          p = m.R * (p + v * m.dt) + m.T;
          v = m.R * v;
        }
      }
      Vec2 xy = p.head<2>() / p.z();
      if (!consistent) {
        xy += Vec2(rng.normal(0, 1e-3), rng.normal(0, 1e-3));
      }
      acc.addBearing(xy);
      O.middleRows<2>(2 * k) = pseudoLinearRows(xy) * Phi;
    }
    const ObservabilityReport r = acc.report(&s0);
    CAPTURE(trial, n, consistent);

    const Eigen::VectorXd norms = O.colwise().norm().transpose();
    CHECK_CLOSE(r.column_norms, norms, 1e-13 * norms.norm());
    const Eigen::MatrixXd OD = O * norms.cwiseInverse().asDiagonal();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(OD, Eigen::ComputeFullV);
    Vec7 sv = Vec7::Zero();
    sv.head(svd.singularValues().size()) = svd.singularValues();
    // Singular values to a few roundings of the largest (their absolute accuracy).
    CHECK_CLOSE(r.singular_values, sv, 1e-13 * sv(0));
    int rank = 0;
    for (int i = 0; i < 7; ++i) {
      rank += sv(i) > ObservabilityOptions{}.rank_tolerance * sv(0) ? 1 : 0;
    }
    CHECK(r.rank == rank);
    CHECK(r.index == Approx(sv(5) / sv(0)).margin(1e-13));
    if (consistent && rank == 6) {
      // A unique null vector: the same up to sign, and it is s_0.
      Vec7 null_s = norms.cwiseInverse().asDiagonal() * svd.matrixV().col(6);
      null_s.normalize();
      const double sign = null_s.dot(r.null_vector) < 0 ? -1.0 : 1.0;
      CHECK_CLOSE(r.null_vector, sign * null_s, 1e-8);
      CHECK(r.null_angle < kAngleBound);
    }
    if (!consistent && n >= 4) {
      CHECK(r.rank == 7);  // noisy bearings fill the null space
    }
  }
}

// ---------------------------------------------------------------------------------------
// 4. The posterior Cramér-Rao bound

namespace {

// The PCRB scene: a camera sweeping sideways at 1 m/s past a target 4 m ahead that walks
// at 0.4 m/s, weaving back and forth along its optical axis with amplitude `weave` [m] at
// 0.5 Hz (peak acceleration weave * pi^2 m/s^2). Without the weave the camera moves at
// constant velocity and the track is not observable.
Track sweepTrack(int frames, double weave) {
  return makeTrack(
      frames,
      [weave](double t) {
        SE3 T;
        T.R = lookingAlongY() * so3Exp(Vec3(0.0, 0.0, 0.05 * t));
        T.t = kCameraStart + Vec3(1.0 * t, weave * std::sin(kPi * t), 0.0);
        return T;
      },
      Vec3(0.3, 4.0, 1.2), Vec3(0.4, 0.0, 0.05));
}

Vec6 trueState(const Track& tr, int k) {
  Vec6 z;
  z << tr.pc(k), tr.vc(k);
  return z;
}

// Tracker options with a prior narrow enough for an EKF to be nearly linear (depth sd 8 cm
// at 4 m, 2 %; velocity sd 0.1 m/s), and a slowly accelerating target (0.02 m/s^2).
BotOptions narrowPrior() {
  BotOptions o;
  o.inverse_depth_sigma = 0.005;
  o.sigma_velocity = 0.1;
  o.sigma_acc = 0.02;
  return o;
}

// One step of the target, written out from the model (independent of
// cartesianTargetPredict): p+ = R (p + v dt + a dt^2/2) + T, v+ = R (v + a dt).
Vec6 stepTarget(const Vec6& z, const EgoMotion& m, const Vec3& a) {
  Vec6 next;
  next << m.R * (z.head<3>() + z.tail<3>() * m.dt + 0.5 * m.dt * m.dt * a) + m.T, m.R * (z.tail<3>() + a * m.dt);
  return next;
}

// Its Jacobians, also written out: F = [[R, R dt], [0, R]], G = [R dt^2/2 ; R dt] and, for
// the ego-motion perturbation (R Exp(dtheta), T + dT), J_m = [[I, -R [p + v dt]x], [0, -R [v]x]].
Mat6 transitionOf(const EgoMotion& m) {
  Mat6 F = Mat6::Zero();
  F.topLeftCorner<3, 3>() = m.R;
  F.topRightCorner<3, 3>() = m.R * m.dt;
  F.bottomRightCorner<3, 3>() = m.R;
  return F;
}
Eigen::Matrix<double, 6, 3> noiseInputOf(const EgoMotion& m) {
  Eigen::Matrix<double, 6, 3> G;
  G << 0.5 * m.dt * m.dt * m.R, m.dt * m.R;
  return G;
}
Mat6 egoJacobianOf(const Vec6& z, const EgoMotion& m) {
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = Mat3::Identity();
  J.topRightCorner<3, 3>() = -m.R * hat(z.head<3>() + z.tail<3>() * m.dt);
  J.bottomRightCorner<3, 3>() = -m.R * hat(z.tail<3>());
  return J;
}

// A^-1 of a symmetric positive definite A by Cholesky.
Mat6 spdInverseForTest(const Mat6& A) { return Eigen::LLT<Mat6>(A).solve(Mat6::Identity()); }

// The smallest eigenvalue of the symmetric A, relative to the largest |eigenvalue| of B: a
// Loewner-order test A >= 0 up to rounding of matrices the size of B.
double minEigRelative(const Mat6& A, const Mat6& B) {
  const Eigen::SelfAdjointEigenSolver<Mat6> ea(0.5 * (A + A.transpose()));
  const Eigen::SelfAdjointEigenSolver<Mat6> eb(0.5 * (B + B.transpose()));
  return ea.eigenvalues()(0) / eb.eigenvalues().cwiseAbs().maxCoeff();
}

// The bound along a track: prior at frame 0 (the initialising pixel), then predict and
// update for frames 1..n-1 when fuse(k) says so. Bounds per frame.
std::vector<Mat6> boundAlong(const Track& tr, const Pinhole& cam, const BotOptions& opt, double sigma_px,
                             const std::function<bool(int)>& fuse = [](int) { return true; },
                             std::vector<Mat6>* information = nullptr) {
  PosteriorCrb crb(cam, botPriorCartesian(cam, opt, tr.pc(0), sigma_px), opt.sigma_acc);
  std::vector<Mat6> out{crb.bound()};
  if (information != nullptr) {
    information->assign(1, crb.information());
  }
  for (int k = 1; k < tr.frames(); ++k) {
    crb.predict(egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt));
    if (fuse(k)) {
      crb.update(tr.pc(k), sigma_px);
    }
    out.push_back(crb.bound());
    if (information != nullptr) {
      information->push_back(crb.information());
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Cartesian target step: Jacobians against central differences", "[observability][jacobian]") {
  // Ordinary turn, no turn (angle 0), a turn of exactly pi, a frame interval of 0.5 s, with
  // and without acceleration; the ego-motion is perturbed as the tracker does,
  // (R Exp(dtheta), T + dT), tau = [dT ; dtheta].
  const std::vector<Mat3> rotations = {so3Exp(Vec3(0.02, -0.05, 0.01)), Mat3::Identity(), rotX(kPi),
                                       so3Exp(Vec3(1.0, 0.5, -0.7))};
  for (const Mat3& R : rotations) {
    for (double dt : {kDt, 0.5}) {
      for (const Vec3& a : {Vec3::Zero().eval(), Vec3(0.3, -0.2, 0.5)}) {
        EgoMotion m;
        m.R = R;
        m.T = Vec3(0.03, -0.01, 0.02);
        m.dt = dt;
        Vec6 z;
        z << 0.4, -0.3, 4.0, 0.5, 0.1, -0.2;
        Mat6 J_z;
        Mat6 J_m;
        Eigen::Matrix<double, 6, 3> J_a;
        const Vec6 next = cartesianTargetPredict(z, m, a, &J_z, &J_m, &J_a);
        CHECK_CLOSE(next, stepTarget(z, m, a), 1e-14 * next.norm());

        const auto of_z = [&](const Vec6& zz) -> Eigen::VectorXd { return cartesianTargetPredict(zz, m, a); };
        const auto of_a = [&](const Vec3& aa) -> Eigen::VectorXd { return cartesianTargetPredict(z, m, aa); };
        const auto of_tau = [&](const Vec6& tau) -> Eigen::VectorXd {
          EgoMotion mp = m;
          mp.R = m.R * so3Exp(tau.tail<3>());
          mp.T = m.T + tau.head<3>();
          return cartesianTargetPredict(z, mp, a);
        };
        CHECK_MATRIX_NEAR(J_z, numericJacobian(of_z, z), 1e-8);
        CHECK_MATRIX_NEAR(J_a, numericJacobian(of_a, a), 1e-8);
        CHECK_MATRIX_NEAR(J_m, numericJacobian(of_tau, Vec6::Zero().eval()), 1e-8);
      }
    }
  }
}

TEST_CASE("botPriorCartesian is the tracker's initial covariance mapped through its Jacobian",
          "[observability][jacobian]") {
  // The tracker's initialisation as a function of its noise, (uv, w) -> p_c = backProject(uv) / w,
  // differentiated numerically at the truth: at the principal point, at an image corner, near
  // (0.3 m) and far (30 m).
  const Pinhole cam;
  BotOptions opt;
  const double sigma_px = 0.8;
  const std::vector<Vec3> points = {Vec3(0.0, 0.0, 4.0), Vec3(0.4, 0.3, 4.0), Vec3(-0.19, -0.14, 0.3),
                                    Vec3(19.0, 14.0, 30.0)};
  for (const Vec3& p : points) {
    CAPTURE(p.transpose());
    const Vec3 noise0(project(cam, p).x(), project(cam, p).y(), 1.0 / p.z());
    const auto init = [&](const Vec3& n) -> Eigen::VectorXd { return backProject(cam, n.head<2>()) / n.z(); };
    const Eigen::MatrixXd J = numericJacobian(init, noise0, 1e-7);
    const Eigen::Vector3d sd(sigma_px, sigma_px, opt.inverse_depth_sigma);
    const Eigen::MatrixXd expected = J * sd.cwiseAbs2().asDiagonal() * J.transpose();
    const Mat6 P = botPriorCartesian(cam, opt, p, sigma_px);
    const Mat3 P_pos = P.topLeftCorner<3, 3>();
    const Mat3 P_vel = P.bottomRightCorner<3, 3>();
    CHECK_MATRIX_NEAR(P_pos, expected, 1e-6 * expected.norm());
    CHECK(P.topRightCorner<3, 3>().isZero(0.0));
    CHECK_MATRIX_NEAR(P_vel, opt.sigma_velocity * opt.sigma_velocity * Mat3::Identity(), 0.0);
  }
}

TEST_CASE("botPriorCartesian matches sampled initialisations", "[observability][statistical]") {
  // N = 20000 initialisations (seed 401): pixel noise on the true pixel, w ~ N(w_true,
  // sigma_w) with sigma_w = 1 % of w_true so that X'/w is linear to 1e-4. Whitened by the
  // prior, the sample covariance of p_c must be I: each entry has standard error
  // <= sqrt(2 / N) = 0.01, the tolerance 0.05 is five of those. A prior 10 % too wide in
  // standard deviation (diagonal 1 / 1.21) must fail the same test.
  const Pinhole cam;
  const Vec3 p_true(0.7, -0.4, 5.0);
  BotOptions opt;
  opt.inverse_depth_sigma = 0.01 / p_true.z();
  const double sigma_px = 1.0;
  const int N = 20000;
  Rng rng(401);
  const Vec2 uv_true = project(cam, p_true);
  Eigen::MatrixXd samples(3, N);
  for (int i = 0; i < N; ++i) {
    const Vec2 uv = uv_true + Vec2(rng.normal(0, sigma_px), rng.normal(0, sigma_px));
    const double w = 1.0 / p_true.z() + rng.normal(0, opt.inverse_depth_sigma);
    samples.col(i) = backProject(cam, uv) / w;
  }
  const Eigen::Vector3d mean = samples.rowwise().mean();
  const Eigen::MatrixXd centred = samples.colwise() - mean;
  const Eigen::Matrix3d C = centred * centred.transpose() / (N - 1);
  const Mat3 P = botPriorCartesian(cam, opt, p_true, sigma_px).topLeftCorner<3, 3>();
  const auto whitened = [&](const Mat3& Pm) -> Mat3 {
    const Eigen::LLT<Mat3> llt(Pm);
    const Mat3 A = llt.matrixL().solve(C);
    return llt.matrixL().solve(A.transpose());
  };
  CHECK_MATRIX_NEAR(whitened(P), Mat3::Identity(), 0.05);
  CHECK((whitened(1.21 * P) - Mat3::Identity()).cwiseAbs().maxCoeff() > 0.05);
}

TEST_CASE("the information recursion is the inverse of a Kalman covariance recursion at the truth",
          "[observability][unit]") {
  // Kalman covariance form, F, Q and H taken at the true states (written out in this file):
  //   P- = F P F^T + sigma_acc^2 G G^T + J_m Sigma_m J_m^T,  K = P- H^T S^-1,  P = P- - K H P-.
  // By the matrix inversion lemma P^-1 = (P-)^-1 + H^T R^-1 H, the information recursion.
  // The camera weaves and turns, and every third ego-motion carries a covariance.
  const Pinhole cam;
  const BotOptions opt;  // the tracker's defaults: wide prior, sigma_acc 0.1 m/s^2
  const double sigma_px = 1.0;
  const Track tr = sweepTrack(60, 0.5);
  Mat6 P = botPriorCartesian(cam, opt, tr.pc(0), sigma_px);
  PosteriorCrb crb(cam, P, opt.sigma_acc);
  CHECK_MATRIX_NEAR(crb.bound(), P, 1e-12 * P.norm());
  for (int k = 1; k < tr.frames(); ++k) {
    EgoMotion m = egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt);
    if (k % 3 == 0) {
      Vec6 sd;
      sd << 1e-3, 2e-3, 1e-3, 2e-4, 1e-4, 3e-4;
      m.cov = sd.cwiseAbs2().asDiagonal();
      m.cov(0, 4) = m.cov(4, 0) = 0.5 * sd(0) * sd(4);
    }
    const Vec6 z_prev = trueState(tr, k - 1);
    const Mat6 F = transitionOf(m);
    const Eigen::Matrix<double, 6, 3> G = noiseInputOf(m);
    const Mat6 Jm = egoJacobianOf(z_prev, m);
    P = F * P * F.transpose() + opt.sigma_acc * opt.sigma_acc * G * G.transpose() + Jm * m.cov * Jm.transpose();
    Eigen::Matrix<double, 2, 3> Hp;
    project(cam, tr.pc(k), &Hp);
    Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Zero();
    H.leftCols<3>() = Hp;
    const Eigen::Matrix2d S = H * P * H.transpose() + sigma_px * sigma_px * Eigen::Matrix2d::Identity();
    const Eigen::Matrix<double, 6, 2> K = Eigen::LLT<Eigen::Matrix2d>(S).solve(H * P).transpose();
    P = P - K * (H * P);
    P = 0.5 * (P + P.transpose());

    crb.predict(m, z_prev);
    crb.update(tr.pc(k), sigma_px);
    CAPTURE(k);
    const Mat6 B = crb.bound();
    // Relative to each entry's scale: the bound spans 1e-6 (lateral) to 1 (velocity).
    const Vec6 scale = P.diagonal().cwiseSqrt();
    const Mat6 rel = scale.cwiseInverse().asDiagonal() * (B - P) * scale.cwiseInverse().asDiagonal();
    CHECK(rel.cwiseAbs().maxCoeff() < 1e-9);
    CHECK(std::sqrt(B.topLeftCorner<3, 3>().trace()) == Approx(crb.positionRmseBound()).epsilon(1e-14));
    CHECK(std::sqrt(B.bottomRightCorner<3, 3>().trace()) == Approx(crb.velocityRmseBound()).epsilon(1e-14));
  }
  CHECK(crb.positionRmseBound() < 0.5 * std::sqrt(botPriorCartesian(cam, opt, tr.pc(0), sigma_px).topLeftCorner<3, 3>().trace()));
}

TEST_CASE("with a known camera predict(m) and predict(m, z) agree", "[observability][unit]") {
  const Pinhole cam;
  const BotOptions opt;
  const Track tr = sweepTrack(10, 0.5);
  const Mat6 P0 = botPriorCartesian(cam, opt, tr.pc(0), 1.0);
  PosteriorCrb a(cam, P0, opt.sigma_acc);
  PosteriorCrb b(cam, P0, opt.sigma_acc);
  for (int k = 1; k < tr.frames(); ++k) {
    const EgoMotion m = egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt);
    a.predict(m);
    b.predict(m, trueState(tr, k - 1));
    a.update(tr.pc(k), 1.0);
    b.update(tr.pc(k), 1.0);
  }
  CHECK_MATRIX_NEAR(a.information(), b.information(), 0.0);
}

TEST_CASE("the bound decreases with every bearing of an observable track", "[observability][unit]") {
  const Pinhole cam;
  const double sigma_px = 1.0;
  const Track tr = sweepTrack(90, 0.5);

  SECTION("without process noise the information on the first state grows with every bearing") {
    // sigma_acc = 0: z_k = Phi_k z_0 exactly, so Phi_k^T J_k Phi_k is the information on z_0
    // from the prior and bearings 1..k. It can only grow (Loewner order), and the bound on
    // the first position must fall strictly while the track stays observable.
    BotOptions opt;
    opt.sigma_acc = 0.0;
    std::vector<Mat6> info;
    boundAlong(tr, cam, opt, sigma_px, [](int) { return true; }, &info);
    Mat6 Phi = Mat6::Identity();
    Mat6 previous = info[0];
    double previous_rmse = std::sqrt(spdInverseForTest(previous).topLeftCorner<3, 3>().trace());
    for (int k = 1; k < tr.frames(); ++k) {
      Phi = transitionOf(egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt)) * Phi;
      const Mat6 J0 = Phi.transpose() * info[k] * Phi;
      CAPTURE(k);
      CHECK(minEigRelative(J0 - previous, J0) > -1e-12);
      const double rmse = std::sqrt(spdInverseForTest(J0).topLeftCorner<3, 3>().trace());
      CHECK(rmse < previous_rmse);
      previous = J0;
      previous_rmse = rmse;
    }
  }

  SECTION("with process noise more bearings give a smaller bound at every frame") {
    const BotOptions opt;
    const std::vector<Mat6> every = boundAlong(tr, cam, opt, sigma_px);
    const std::vector<Mat6> half = boundAlong(tr, cam, opt, sigma_px, [](int k) { return k % 2 == 0; });
    const std::vector<Mat6> none = boundAlong(tr, cam, opt, sigma_px, [](int) { return false; });
    for (int k = 1; k < tr.frames(); ++k) {
      CAPTURE(k);
      CHECK(minEigRelative(half[k] - every[k], half[k]) > -1e-12);
      CHECK(minEigRelative(none[k] - half[k], none[k]) > -1e-12);
    }
    // Twice the bearings: the final position bound 0.82 x (measured), not 1/sqrt(2), because
    // the target's acceleration keeps erasing what older bearings said.
    CHECK(std::sqrt(every.back().topLeftCorner<3, 3>().trace()) <
          0.9 * std::sqrt(half.back().topLeftCorner<3, 3>().trace()));
  }
}

TEST_CASE("the bound of an unobservable track stays at the prior, an observable one falls",
          "[observability][unit]") {
  // The sweep without weave is a constant-velocity camera (rank 5): the bearings never pin
  // the depth down, and the position bound after 3 s stays at the prior's level (measured
  // 1.2 x the prior's trace: process noise adds more than the bearings remove). With 0.5 m of
  // weave it falls to 0.09 x.
  const Pinhole cam;
  const BotOptions opt = narrowPrior();
  const double sigma_px = 0.3;
  for (double weave : {0.0, 0.5}) {
    CAPTURE(weave);
    const Track tr = sweepTrack(91, weave);
    const std::vector<Mat6> b = boundAlong(tr, cam, opt, sigma_px);
    const double ratio = b.back().topLeftCorner<3, 3>().trace() / b.front().topLeftCorner<3, 3>().trace();
    if (weave == 0.0) {
      CHECK(ratio > 0.8);
      CHECK(rankStats(tr, 4).last.rank == 5);
    } else {
      CHECK(ratio < 0.15);
      CHECK(rankStats(tr, 4).last.rank == 6);
    }
  }
}

namespace {

// Mean squared errors of a Cartesian EKF over Monte Carlo runs, with their standard errors.
struct McResult {
  std::vector<double> mse_p, mse_v;  // per frame, position [m^2] and velocity [m^2/s^2]
  std::vector<double> se_p, se_v;    // standard errors of those means
};

// The EKF of the Monte Carlo test, z = [p_c ; v_c], written here from the model: each run
// draws the initial estimate from N(z_true, P0) (the prior the bound starts from), the
// target's accelerations from N(0, sigma_acc^2 I) and the pixel noise from N(0, sigma_px^2 I),
// each from its own stream (seed 2024, run index, stream name). The camera is known.
McResult runMonteCarlo(const Track& tr, const Pinhole& cam, const BotOptions& opt, double sigma_px, int runs) {
  const int n = tr.frames();
  McResult r;
  std::vector<double> s2p(n, 0.0), s2v(n, 0.0);
  r.mse_p.assign(n, 0.0);
  r.mse_v.assign(n, 0.0);
  const Mat6 P0 = botPriorCartesian(cam, opt, tr.pc(0), sigma_px);
  const Mat6 L0 = Eigen::LLT<Mat6>(P0).matrixL();
  for (int run = 0; run < runs; ++run) {
    Rng rng_init(2024, run, "pcrb-mc/init");
    Rng rng_acc(2024, run, "pcrb-mc/acceleration");
    Rng rng_px(2024, run, "pcrb-mc/pixel");
    Vec6 z = trueState(tr, 0);
    Vec6 noise;
    for (int i = 0; i < 6; ++i) {
      noise(i) = rng_init.normal();
    }
    Vec6 zh = z + L0 * noise;
    Mat6 P = P0;
    for (int k = 0; k < n; ++k) {
      if (k > 0) {
        const EgoMotion m = egoBetween(tr.T_wc[k - 1], tr.T_wc[k], kDt);
        const Vec3 a(rng_acc.normal(0, opt.sigma_acc), rng_acc.normal(0, opt.sigma_acc),
                     rng_acc.normal(0, opt.sigma_acc));
        z = stepTarget(z, m, a);
        zh = stepTarget(zh, m, Vec3::Zero());
        const Mat6 F = transitionOf(m);
        const Eigen::Matrix<double, 6, 3> G = noiseInputOf(m);
        P = F * P * F.transpose() + opt.sigma_acc * opt.sigma_acc * G * G.transpose();
        const Vec2 uv = project(cam, z.head<3>()) + Vec2(rng_px.normal(0, sigma_px), rng_px.normal(0, sigma_px));
        Eigen::Matrix<double, 2, 3> Hp;
        const Vec2 uv_pred = project(cam, zh.head<3>(), &Hp);
        Eigen::Matrix<double, 2, 6> H = Eigen::Matrix<double, 2, 6>::Zero();
        H.leftCols<3>() = Hp;
        const Eigen::Matrix2d S = H * P * H.transpose() + sigma_px * sigma_px * Eigen::Matrix2d::Identity();
        const Eigen::Matrix<double, 6, 2> K = Eigen::LLT<Eigen::Matrix2d>(S).solve(H * P).transpose();
        zh += K * (uv - uv_pred);
        P = P - K * (H * P);
        P = 0.5 * (P + P.transpose());
      }
      const double ep = (zh - z).head<3>().squaredNorm();
      const double ev = (zh - z).tail<3>().squaredNorm();
      r.mse_p[k] += ep;
      r.mse_v[k] += ev;
      s2p[k] += ep * ep;
      s2v[k] += ev * ev;
    }
  }
  for (int k = 0; k < n; ++k) {
    r.mse_p[k] /= runs;
    r.mse_v[k] /= runs;
    r.se_p.push_back(std::sqrt((s2p[k] / runs - r.mse_p[k] * r.mse_p[k]) / (runs - 1)));
    r.se_v.push_back(std::sqrt((s2v[k] / runs - r.mse_v[k] * r.mse_v[k]) / (runs - 1)));
  }
  return r;
}

// The Monte Carlo comparison: the weaving sweep (91 frames, 3 s, 0.5 m weave, target at 4 m),
// pixel sd 0.3 px, the narrow prior. At the checked frames the EKF's MSE of position and of
// velocity (traces) must be at most (1 + excess) times the bound plus three standard errors,
// and at least the bound minus three standard errors. A bound from a pixel sd 30 % too small
// must fail the upper test at the last frame, so the check is not vacuous.
void checkEkfAgainstBound(int runs, double excess) {
  const Pinhole cam;
  const BotOptions opt = narrowPrior();
  const double sigma_px = 0.3;
  const Track tr = sweepTrack(91, 0.5);
  const std::vector<Mat6> bound = boundAlong(tr, cam, opt, sigma_px);
  const McResult mc = runMonteCarlo(tr, cam, opt, sigma_px, runs);
  for (int k : {0, 1, 5, 15, 30, 45, 60, 90}) {
    const double bp = bound[k].topLeftCorner<3, 3>().trace();
    const double bv = bound[k].bottomRightCorner<3, 3>().trace();
    CAPTURE(runs, k, bp, mc.mse_p[k], mc.se_p[k], bv, mc.mse_v[k], mc.se_v[k]);
    CHECK(mc.mse_p[k] >= bp - 3.0 * mc.se_p[k]);
    CHECK(mc.mse_v[k] >= bv - 3.0 * mc.se_v[k]);
    CHECK(mc.mse_p[k] <= (1.0 + excess) * bp + 3.0 * mc.se_p[k]);
    CHECK(mc.mse_v[k] <= (1.0 + excess) * bv + 3.0 * mc.se_v[k]);
  }
  const double wrong = boundAlong(tr, cam, opt, 0.7 * sigma_px).back().topLeftCorner<3, 3>().trace();
  CHECK(mc.mse_p.back() > (1.0 + excess) * wrong + 3.0 * mc.se_p.back());
}

}  // namespace

TEST_CASE("a nearly linear EKF reaches the bound (Monte Carlo, 5000 runs)", "[observability][statistical]") {
  // N = 5000 runs, seeds (2024, run, stream); the standard error of an MSE trace is about
  // 2 % of the bound (position) and 1-2 % (velocity). Measured MSE / bound at frames 0, 1, 5,
  // 15, 30, 45, 60, 90: position 1.022 1.022 1.028 1.044 1.054 1.069 0.980 0.989, velocity
  // 0.987 1.000 0.998 1.039 1.039 1.052 0.998 1.003. The [slow] test below (20000 runs) puts
  // the EKF's true excess at 3 % at most (frame 45), the cost of linearising at its estimate
  // while the depth is still uncertain; 5 % allows for it. The bound of a pixel sd 30 % too
  // small is beaten by a factor 1.43, far outside the tolerance.
  checkEkfAgainstBound(5000, 0.05);
}

TEST_CASE("a nearly linear EKF reaches the bound (Monte Carlo, 20000 runs)", "[observability][statistical][slow]") {
  // N = 20000 runs, same seeds; standard error about 1 %. Measured MSE / bound at the same
  // frames: position 0.998 0.999 1.005 1.018 1.023 1.031 0.987 1.010, velocity 0.996 0.999
  // 1.004 1.016 1.017 1.029 1.000 1.005.
  checkEkfAgainstBound(20000, 0.04);
}
