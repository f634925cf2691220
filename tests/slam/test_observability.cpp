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
// about `amp` (translation [m]) or `amp` (rotation [rad]).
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

// Builds a track from a camera pose as a function of time.
Track makeTrack(int frames, const std::function<SE3(double)>& pose) {
  Track tr;
  tr.v_w = kTargetVelocity;
  for (int k = 0; k < frames; ++k) {
    const double t = k * kDt;
    tr.T_wc.push_back(pose(t));
    tr.p_w.push_back(kTargetStart + kTargetVelocity * t);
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

// Camera driving a circle of radius 10 m at 0.5 m/s, turning left with its heading.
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
//   rounding floor (sigma_6 of the rank-5 cases, sigma_7 of all): <= 2.8e-16 at 300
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

TEST_CASE("explore pcrb figures", "[.][explore]") {
}
