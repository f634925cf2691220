// The unobservable global transformation of visual SLAM in the linearised filter (docs/vislam.md,
// "Error forms"): moving the pose and the whole map by one rigid transform changes no stereo
// pixel, so no measurement may carry information along those 6 directions N. The tests check
// (1) the invariant form's measurement Jacobians numerically and that they annihilate its
// constant N at any estimate, (2) over a simulated run, the filter's own linearisation (F, the
// reset G, H) against N: the analytic N at each estimate and N carried through the filter's
// transitions (the observability matrix H_k Phi_k,0 N_0), and (3) the information the filter
// gains along N: the world-frame pose covariance, which starts with the global uncertainty
// P0 and so can never fall below it in truth.
#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <map>

#include "tests/slam/matrix_match.hpp"
#include "tests/slam/vislam_sim.hpp"

using namespace slam;

namespace {

// The reduced stereo measurement [uL, (vL + vR) / 2, uR] of the filter.
Vec3 reduced(const StereoRig& rig, const SE3& T, const Vec3& m) {
  const Vec4 z = stereoProject(rig, T, m);
  return Vec3(z(0), 0.5 * (z(1) + z(3)), z(2));
}

struct RunStats {
  double max_hn_analytic = 0;     // max over frames of |H N(x_k)| / (|H| |N|)
  double max_hn_propagated = 0;   // max over frames of |H Phi N_0| / (|H| |Phi N_0|)
  double min_floor = 1e300;       // min over frames of lambda_min(P0^-1/2 P_world P0^-1/2)
};

RunStats observe(VislamErrorForm form, std::uint64_t seed, bool print) {
  const slam_test::VislamSim s;
  const auto run = slam_test::simulateVislam(s, seed);
  VislamOptions o;
  o.mode = VislamMode::Slam;
  o.error_form = form;
  o.W = s.W();
  o.drop_after_frames = 1000;
  VislamEkf::InitialPose init;
  Vec6 d0;
  d0 << Vec3::Constant(0.1 * 0.1), Vec3::Constant(0.01 * 0.01);
  init.P = d0.asDiagonal();  // right perturbation at T = I: also the world-frame covariance
  const Mat6 P0_isqrt = d0.cwiseSqrt().cwiseInverse().asDiagonal();
  VislamEkf ekf(s.rig(), o, init);
  const bool inv = form == VislamErrorForm::Invariant;
  // N carried through the filter's transitions: the pose block and one block per landmark.
  Mat6 Np = inv ? Mat6::Identity() : se3Adjoint(inverse(init.T_wi));
  std::map<int, Mat36> Nm;
  RunStats st;
  int frame = 0;
  for (const SensorEvent& e : run.events) {
    if (e.kind() != SensorKind::Stereo) {
      ekf.process(e);
      continue;
    }
    ekf.advance(e.t);
    const SE3 T_prior = ekf.imuPose();
    std::map<int, Vec3> m_prior;
    for (const auto& l : ekf.landmarks()) m_prior[l.id] = l.p_w;
    ekf.process(e);
    const VislamLinearisation& lin = ekf.linearisation();
    Np = lin.F * Np;  // to this frame's prior
    for (const auto& r : lin.rows) {
      REQUIRE(r.in_state);
      Eigen::Matrix<double, 3, 9> H;
      H << r.H_T, r.H_m;
      // The analytic N at the prior estimate the update linearised about.
      Eigen::Matrix<double, 9, 6> Na, Nc;
      if (inv) {
        Na << Mat6::Identity(), Mat3::Identity(), Mat3::Zero();
      } else {
        Na << se3Adjoint(inverse(T_prior)), Mat3::Identity(), -hat(m_prior.at(r.id));
      }
      Nc << Np, Nm.at(r.id);
      st.max_hn_analytic = std::max(st.max_hn_analytic, (H * Na).norm() / (H.norm() * Na.norm()));
      st.max_hn_propagated = std::max(st.max_hn_propagated, (H * Nc).norm() / (H.norm() * Nc.norm()));
    }
    Np = lin.G * Np;  // the update's reset
    const SE3 T_post = ekf.imuPose();
    for (const auto& l : ekf.landmarks()) {
      if (Nm.count(l.id) || l.first_frame != frame) continue;
      // A new landmark m = T q: its error is J_m_T (pose error) + pixel noise.
      Mat36 J;
      if (inv)
        J << Mat3::Identity(), Mat3::Zero();
      else
        J << T_post.R, -T_post.R * hat(T_post.R.transpose() * (l.p_w - T_post.t));
      Nm[l.id] = J * Np;
    }
    // The world-frame pose covariance against the initial (global) one.
    const Mat6 Ad = se3Adjoint(T_post);
    const Mat6 Pw = Ad * ekf.imuCovariance() * Ad.transpose();
    const double floor = Eigen::SelfAdjointEigenSolver<Mat6>(P0_isqrt * Pw * P0_isqrt).eigenvalues().minCoeff();
    st.min_floor = std::min(st.min_floor, floor);
    ++frame;
  }
  REQUIRE_FALSE(ekf.diverged());
  if (print)
    std::printf("%s form, seed %llu: max |H N(x)| / |H||N| %.3g, max |H Phi N0| / |H||Phi N0| %.3g, "
                "min eig of P0^-1/2 P_world P0^-1/2 %.4f\n",
                vislamErrorFormName(form), static_cast<unsigned long long>(seed), st.max_hn_analytic,
                st.max_hn_propagated, st.min_floor);
  return st;
}

}  // namespace

TEST_CASE("vislam invariant error: H_T = [-H_m, 0] numerically, and H N = 0 for the constant N", "[vislam][jacobian]") {
  const slam_test::VislamSim s;
  const StereoRig rig = s.rig();
  const SE3 T{so3Exp(Vec3(0.3, -0.5, 2.0)), Vec3(4.0, -2.0, 0.7)};
  const Vec3 m = T.R * Vec3(9.0, 1.5, -0.5) + T.t;  // ahead of the camera
  // h(exp(xi^) T, Exp(phi) m + Jl(phi) dm), the error x = [rho ; phi ; dm].
  auto h = [&](const Eigen::Matrix<double, 9, 1>& x) {
    const Vec6 xi = x.head<6>();
    const Vec3 phi = xi.tail<3>();
    return reduced(rig, compose(se3Exp(xi), T), Vec3(so3Exp(phi) * m + so3LeftJacobian(phi) * x.tail<3>()));
  };
  Eigen::Matrix<double, 3, 9> Hn;
  const double eps = 1e-6;
  for (int j = 0; j < 9; ++j) {
    Eigen::Matrix<double, 9, 1> dp = Eigen::Matrix<double, 9, 1>::Zero(), dm = dp;
    dp(j) = eps;
    dm(j) = -eps;
    Hn.col(j) = (h(dp) - h(dm)) / (2 * eps);
  }
  // The filter's Jacobians: one landmark in the state at m, the pose at T.
  VislamOptions o;
  o.error_form = VislamErrorForm::Invariant;
  o.gate_alpha = 0.0;
  VislamEkf::InitialPose init;
  init.T_wi = T;
  init.P = 1e-4 * Mat6::Identity();
  VislamEkf ekf(rig, o, init);
  StereoFrame f;
  f.t = 0.0;
  f.features.push_back({3, stereoProject(rig, T, m), 1.0});
  ekf.process({0.0, 0, f});  // adds it
  REQUIRE(ekf.dim() == 9);
  f.t = 1e-9;
  ekf.process({f.t, 0, f});  // fuses it (zero innovation at the triangulated point)
  REQUIRE(ekf.linearisation().rows.size() == 1);
  const auto& r = ekf.linearisation().rows[0];
  Eigen::Matrix<double, 3, 9> H;
  H << r.H_T, r.H_m;
  CHECK_MATRIX_NEAR(H, Hn, 1e-5 * Hn.norm());
  Eigen::Matrix<double, 9, 6> N;
  N << Mat6::Identity(), Mat3::Identity(), Mat3::Zero();
  CHECK((Hn * N).norm() < 1e-6 * Hn.norm());
}

// Test size: one 300-frame run per seed (1, 2), initial pose sd 0.1 m and 0.01 rad per axis.
// The invariant form's H annihilates its N to rounding (1e-12 asserted) and the world-frame pose
// covariance stays above P0 (min eigenvalue ratio >= 1 - 1e-6); the body form's does neither:
// measured |H Phi N0| / |H||Phi N0| 5e-3 and a ratio 0.985 / 0.990 (1e-4 and 1 - 1e-3 asserted).
TEST_CASE("vislam observability: the linearised filter and the unobservable global transformation", "[vislam][statistical]") {
  for (std::uint64_t seed : {1u, 2u}) {
    const RunStats inv = observe(VislamErrorForm::Invariant, seed, true);
    const RunStats body = observe(VislamErrorForm::Body, seed, true);
    CHECK(inv.max_hn_analytic < 1e-12);
    CHECK(inv.max_hn_propagated < 1e-12);
    CHECK(inv.min_floor >= 1.0 - 1e-6);
    CHECK(body.max_hn_propagated > 1e-4);
    CHECK(body.min_floor < 1.0 - 1e-3);
  }
}
