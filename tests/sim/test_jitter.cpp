// Tests of sim/jitter: the RMS and band of the hand-shake model, its determinism, and the
// exact derivatives of the jittered camera state.

#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <unsupported/Eigen/FFT>

#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "sim/jitter.hpp"
#include "tests/sim/camera_state_checks.hpp"
#include "tests/slam/matrix_match.hpp"
#include "sim/trajectory.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/util/rng.hpp"

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

sim::JitterConfig jitterConfig() {
  sim::JitterConfig cfg;
  cfg.translation_rms = 0.002;  // 2 mm
  cfg.rotation_rms = 0.01;      // ~0.6 deg
  cfg.band_low = 0.5;
  cfg.band_high = 5.0;
  cfg.components = 64;
  return cfg;
}

/// Axis i (0..2: d_c, 3..5: theta) of a sample.
double axisOf(const sim::JitterSample& j, int i) { return i < 3 ? j.d_c(i) : j.theta(i - 3); }

/// Samples of every axis over [0, duration) at rate [Hz].
std::array<std::vector<double>, 6> sampleAxes(const sim::HandShake& hs, double duration, double rate) {
  const int n = static_cast<int>(std::lround(duration * rate));
  std::array<std::vector<double>, 6> x;
  for (auto& v : x) v.resize(n);
  for (int i = 0; i < n; ++i) {
    const sim::JitterSample j = hs.at(i / rate);
    for (int a = 0; a < 6; ++a) x[a][i] = axisOf(j, a);
  }
  return x;
}

using slambot_test::checkDerivatives;
using slambot_test::StateFn;

/// A jitter given by cubic polynomials in tau = t - t0: value c0 + c1 tau + c2 tau^2 + c3 tau^3
/// for d_c and theta, with exact derivatives. Lets a test put theta exactly at 0, at 1e-5
/// or at a large angle at a chosen time.
struct PolyJitter {
  double t0;
  Vector3d d[4], th[4];
  sim::JitterSample at(double t) const {
    const double u = t - t0;
    sim::JitterSample j;
    j.d_c = d[0] + u * d[1] + u * u * d[2] + u * u * u * d[3];
    j.d_c_dot = d[1] + 2 * u * d[2] + 3 * u * u * d[3];
    j.d_c_ddot = 2 * d[2] + 6 * u * d[3];
    j.theta = th[0] + u * th[1] + u * u * th[2] + u * u * u * th[3];
    j.theta_dot = th[1] + 2 * u * th[2] + 3 * u * u * th[3];
    j.theta_ddot = 2 * th[2] + 6 * u * th[3];
    return j;
  }
};

}  // namespace

TEST_CASE("hand-shake RMS per axis matches the configuration", "[jitter][statistical]") {
  // Test size: 600 s at 200 Hz = 120000 samples per axis, seed 11. The mean square of a sum
  // of M sinusoids of amplitude a is M a^2 / 2 = rms^2 plus cross terms that average out
  // as 1 / (2 pi |f_i - f_j| T); for stratified frequencies (mean spacing 0.07 Hz) over
  // T = 600 s they stay well below 1% of rms^2, hence the 2% bound on the RMS.
  slam::Rng rng(11);
  const sim::JitterConfig cfg = jitterConfig();
  const sim::HandShake hs(cfg, rng);
  REQUIRE(hs.active());
  const auto x = sampleAxes(hs, 600.0, 200.0);
  for (int a = 0; a < 6; ++a) {
    double ss = 0.0;
    for (double v : x[a]) ss += v * v;
    const double rms = std::sqrt(ss / x[a].size());
    const double want = a < 3 ? cfg.translation_rms : cfg.rotation_rms;
    INFO("axis " << a << ": rms " << rms << ", configured " << want);
    CHECK(rms == Approx(want).epsilon(0.02));
  }
}

TEST_CASE("hand-shake power lies in the configured band", "[jitter][statistical]") {
  // Test size: 600 s at 200 Hz per axis, seeds 5 and 6. Power spectrum by FFT of the
  // Hann-windowed signal; the window spreads a sinusoid over its main lobe of +-2 bins and
  // its side lobes fall as 1/k^3, so bins within 3 resolution steps (3/600 Hz) of the band
  // edges count as in-band. A wrong frequency unit (rad/s vs Hz) or a stray DC term puts
  // most of the power outside and fails by far.
  struct Case {
    double low, high;
    int components;
    std::uint64_t seed;
  };
  for (const Case& c : {Case{0.5, 5.0, 64, 5}, Case{1.0, 2.0, 16, 6}}) {
    sim::JitterConfig cfg = jitterConfig();
    cfg.band_low = c.low;
    cfg.band_high = c.high;
    cfg.components = c.components;
    slam::Rng rng(c.seed);
    const sim::HandShake hs(cfg, rng);
    const double duration = 600.0, rate = 200.0;
    const auto x = sampleAxes(hs, duration, rate);
    const std::size_t n = x[0].size();
    Eigen::FFT<double> fft;
    for (int a = 0; a < 6; ++a) {
      std::vector<double> w(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double hann = 0.5 - 0.5 * std::cos(2.0 * 3.14159265358979323846 * i / n);
        w[i] = hann * x[a][i];
      }
      std::vector<std::complex<double>> spec;
      fft.fwd(spec, w);
      double total = 0.0, inside = 0.0;
      const double df = 1.0 / duration;
      for (std::size_t k = 0; k <= n / 2; ++k) {  // one-sided: real signal
        const double p = std::norm(spec[k]);
        const double f = k * df;
        total += p;
        if (f >= c.low - 3 * df && f <= c.high + 3 * df) inside += p;
      }
      INFO("band [" << c.low << ", " << c.high << "] Hz, axis " << a << ": in-band fraction " << inside / total);
      CHECK(inside / total >= 0.99);
    }
  }
}

TEST_CASE("hand-shake derivatives match central differences", "[jitter][jacobian]") {
  sim::JitterConfig cfg = jitterConfig();
  slam::Rng rng(3);
  const sim::HandShake hs(cfg, rng);
  // Rotation axis (the larger one): amplitude a = 0.01 sqrt(2/64) per component, 64
  // components at up to w = 2 pi 5 = 31 rad/s, so |x'''| <= 64 a w^3 ~ 3.5e3 and
  // |x''''| <= 64 a w^4 ~ 1.1e5. With h = 1e-5 the central difference errs by h^2/6 times
  // these: <= 6e-8 on theta_dot and <= 2e-6 on theta_ddot (values ~ 10); rounding
  // ~1e-16 * 10 / 1e-5 = 1e-10.
  const double h = 1e-5;
  for (double t : {0.0, 0.37, 12.9, 333.3}) {
    INFO("t = " << t);
    const sim::JitterSample s = hs.at(t), sp = hs.at(t + h), sm = hs.at(t - h);
    CHECK_CLOSE(s.d_c_dot, ((sp.d_c - sm.d_c) / (2 * h)).eval(), 1e-7);
    CHECK_CLOSE(s.d_c_ddot, ((sp.d_c_dot - sm.d_c_dot) / (2 * h)).eval(), 2e-6);
    CHECK_CLOSE(s.theta_dot, ((sp.theta - sm.theta) / (2 * h)).eval(), 1e-7);
    CHECK_CLOSE(s.theta_ddot, ((sp.theta_dot - sm.theta_dot) / (2 * h)).eval(), 2e-6);
  }
}

TEST_CASE("applyJitter derivatives match central differences", "[jitter][jacobian]") {
  const auto base = sim::makeBaseTrajectory(slambot_test::perturbedOrbitConfig());

  SECTION("random hand-shake, exaggerated") {
    // 5 cm and 0.2 rad RMS so that the products of base motion and jitter matter. The
    // rotation axis has |x'''| <= 64 a w^3 ~ 7e4 and |x''''| <= 64 a w^4 ~ 2e6 (a = 0.2
    // sqrt(2/64), w <= 31 rad/s). With h = 2e-6 the truncation h^2/6 |x^(k)| is <= 5e-8
    // on the rates and <= 1.4e-6 on the accelerations; rounding ~1e-16 * 10 / 2e-6 = 5e-10.
    sim::JitterConfig cfg = jitterConfig();
    cfg.translation_rms = 0.05;
    cfg.rotation_rms = 0.2;
    slam::Rng rng(8);
    const sim::HandShake hs(cfg, rng);
    const StateFn f = [&](double t) { return sim::applyJitter(base->at(t), hs.at(t)); };
    for (double t : {0.0, 0.41, 2.6, 17.0}) checkDerivatives(f, t, 2e-6, 1e-6, 2e-6);
  }

  SECTION("hard points: theta exactly 0, 1e-5, 1e-3, large") {
    // Polynomial jitter, third derivatives ~ 6 |c3| ~ 10: h = 1e-4 gives truncation
    // ~1e-8 * 10 / 6 ~ 2e-8; rounding 1e-16 * 10 / 1e-4 = 1e-11.
    PolyJitter pj;
    pj.t0 = 1.5;
    pj.d[0] = Vector3d(0.01, -0.02, 0.005);
    pj.d[1] = Vector3d(0.1, 0.05, -0.2);
    pj.d[2] = Vector3d(-0.3, 0.2, 0.1);
    pj.d[3] = Vector3d(0.5, -0.4, 0.3);
    pj.th[1] = Vector3d(0.7, -0.4, 0.9);
    pj.th[2] = Vector3d(-0.6, 1.1, 0.3);
    pj.th[3] = Vector3d(0.4, 0.2, -0.8);
    const Vector3d axis = Vector3d(1.0, -2.0, 0.5).normalized();
    for (double angle : {0.0, 1e-5, 1e-3, 0.19, 0.21, 1.3, 3.0}) {
      INFO("|theta(t0)| = " << angle);
      pj.th[0] = angle * axis;
      const StateFn f = [&](double t) { return sim::applyJitter(base->at(t), pj.at(t)); };
      checkDerivatives(f, pj.t0, 1e-4, 1e-7, 1e-7);
    }
    SECTION("theta_dot along theta (no cross terms) and theta_dot = 0") {
      pj.th[0] = 0.8 * axis;
      pj.th[1] = 0.5 * axis;
      pj.th[2] = Vector3d::Zero();
      pj.th[3] = Vector3d::Zero();
      const StateFn f = [&](double t) { return sim::applyJitter(base->at(t), pj.at(t)); };
      checkDerivatives(f, pj.t0, 1e-4, 1e-7, 1e-7);
      pj.th[1] = Vector3d::Zero();
      pj.th[2] = Vector3d(0.3, 0.1, -0.2);
      checkDerivatives(f, pj.t0, 1e-4, 1e-7, 1e-7);
    }
  }

  SECTION("pose composition") {
    sim::JitterSample j;
    j.d_c = Vector3d(0.01, 0.02, -0.03);
    j.theta = Vector3d(0.05, -0.02, 0.01);
    const sim::CameraState b = base->at(2.0);
    const sim::CameraState s = sim::applyJitter(b, j);
    CHECK_CLOSE(s.T_wc.t, (b.T_wc.t + b.T_wc.R * j.d_c).eval(), 1e-15);
    CHECK_CLOSE(s.T_wc.R, (b.T_wc.R * slam::so3Exp(j.theta)).eval(), 1e-15);
    CHECK(s.t == b.t);
  }
}

TEST_CASE("zero jitter leaves the base state unchanged", "[jitter][unit]") {
  sim::JitterConfig cfg = jitterConfig();
  cfg.translation_rms = 0.0;
  cfg.rotation_rms = 0.0;
  slam::Rng rng(1);
  const sim::HandShake hs(cfg, rng);
  CHECK_FALSE(hs.active());
  const auto base = sim::makeBaseTrajectory(slambot_test::perturbedOrbitConfig());
  for (double t : {0.0, 1.7, 30.0}) {
    const sim::JitterSample j = hs.at(t);
    CHECK(j.d_c.isZero(0.0));
    CHECK(j.theta.isZero(0.0));
    CHECK(j.d_c_ddot.isZero(0.0));
    CHECK(j.theta_ddot.isZero(0.0));
    const sim::CameraState b = base->at(t);
    const sim::CameraState s = sim::applyJitter(b, j);
    CHECK(s.t == b.t);
    CHECK(s.T_wc.R == b.T_wc.R);
    CHECK(s.T_wc.t == b.T_wc.t);
    CHECK(s.v_w == b.v_w);
    CHECK(s.a_w == b.a_w);
    CHECK(s.omega_c == b.omega_c);
    CHECK(s.alpha_c == b.alpha_c);
  }
}

TEST_CASE("hand-shake is deterministic in its seed and draws a fixed count", "[jitter][unit]") {
  const sim::JitterConfig cfg = jitterConfig();
  slam::Rng r1(42), r2(42), r3(43);
  const sim::HandShake a(cfg, r1), b(cfg, r2), c(cfg, r3);
  for (double t : {0.0, 0.5, 9.75}) {
    const sim::JitterSample ja = a.at(t), jb = b.at(t), jc = c.at(t);
    CHECK(ja.d_c == jb.d_c);
    CHECK(ja.theta == jb.theta);
    CHECK(ja.theta_ddot == jb.theta_ddot);
    CHECK(ja.d_c != jc.d_c);
    CHECK(ja.theta != jc.theta);
  }
  // The constructor draws exactly 12 M uniforms (documented order), whatever the RMS.
  sim::JitterConfig zero = cfg;
  zero.translation_rms = zero.rotation_rms = 0.0;
  slam::Rng r4(42), ref(42);
  const sim::HandShake d(zero, r4);
  for (int i = 0; i < 12 * cfg.components; ++i) ref.uniform();
  const std::uint64_t n_ref = ref.next(), n_zero = r4.next(), n_full = r1.next();
  CHECK(n_zero == n_ref);
  CHECK(n_full == n_ref);
}
