// Local maps and the global map (slam/localmaps/, docs/localmaps.md): the Jacobians of
// joining (a point into the global frame, base-frame composition, the camera carried between
// maps) against central differences at ordinary and hard points (rotation 0, 1e-9 rad, exactly
// pi), the joined covariance against the numeric linearisation of the whole transformation,
// and the fusion of a re-observed feature against its closed form.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/localmaps/global_map.hpp"
#include "slam/localmaps/local_map_summary.hpp"
#include "tests/slam/matrix_match.hpp"

using slam::Mat3;
using slam::Mat6;
using slam::SE3;
using slam::Vec3;
using slam_test::MatrixNear;

namespace {

SE3 pose(const Vec3& theta, const Vec3& t) {
  SE3 T;
  T.R = slam::so3Exp(theta);
  T.t = t;
  return T;
}

// Ordinary poses and hard ones: identity, a tiny rotation, exactly pi about two axes.
std::vector<SE3> poses() {
  const Vec3 diag = Vec3(1, 1, 1).normalized();
  return {SE3::Identity(),
          pose(Vec3(1e-9, -2e-9, 0.0), Vec3(0.0, 0.0, 0.0)),
          pose(Vec3(0.3, -0.2, 0.5), Vec3(1.0, -2.0, 0.5)),
          pose(M_PI * Vec3::UnitX(), Vec3(-3.0, 0.2, 1.0)),
          pose(M_PI * diag, Vec3(10.0, 40.0, -1.5)),
          pose(Vec3(-1.2, 2.0, 0.4), Vec3(0.0, 100.0, 2.0))};
}

// A symmetric positive definite n x n matrix of scale s, deterministic.
Eigen::MatrixXd spd(int n, double s, double phase) {
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = std::sin(1.3 * i + 0.7 * j + phase);
  return s * (A * A.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n));
}

}  // namespace

TEST_CASE("local-to-global point transformation Jacobians match central differences", "[localmaps][jacobian]") {
  for (const SE3& T : poses()) {
    for (const Vec3& p : {Vec3(0, 0, 0), Vec3(0.5, -1.0, 3.0), Vec3(-20.0, 5.0, 0.1)}) {
      Eigen::Matrix<double, 3, 6> J_T;
      Mat3 J_p;
      slam::localToGlobal(T, p, &J_T, &J_p);
      const Eigen::MatrixXd nT = slam::numericJacobianPose([&](const SE3& X) { return slam::localToGlobal(X, p); }, T);
      const Eigen::MatrixXd np = slam::numericJacobian([&](const Vec3& q) { return slam::localToGlobal(T, q); }, p);
      CHECK_THAT(Eigen::MatrixXd(J_T), MatrixNear(nT, 1e-6));
      CHECK_THAT(Eigen::MatrixXd(J_p), MatrixNear(np, 1e-6));
    }
  }
}

TEST_CASE("base-frame composition Jacobians match central differences", "[localmaps][jacobian]") {
  for (const SE3& A : poses()) {
    for (const SE3& B : poses()) {
      Mat6 J_A, J_B;
      slam::composeBaseFrame(A, B, &J_A, &J_B);
      const Eigen::MatrixXd nA =
          slam::numericJacobianPose([&](const SE3& X) { return slam::composeBaseFrame(X, B); }, A, slam::PoseMinus{});
      const Eigen::MatrixXd nB =
          slam::numericJacobianPose([&](const SE3& X) { return slam::composeBaseFrame(A, X); }, B, slam::PoseMinus{});
      CHECK_THAT(Eigen::MatrixXd(J_A), MatrixNear(nA, 1e-5));
      CHECK_THAT(Eigen::MatrixXd(J_B), MatrixNear(nB, 1e-5));
    }
  }
}

TEST_CASE("camera relocation between local maps: Jacobians match central differences", "[localmaps][jacobian]") {
  const std::vector<SE3> P = poses();
  for (std::size_t a = 0; a < P.size(); ++a) {
    const SE3& Tj = P[a];
    const SE3& Ti = P[(a + 2) % P.size()];
    const SE3& Tc = P[(a + 3) % P.size()];
    Mat6 J_j, J_i, J_c;
    const SE3 R = slam::relocateCamera(Tj, Ti, Tc, &J_j, &J_i, &J_c);
    // The definition: the camera's global pose is the same seen from either map.
    CHECK((slam::compose(Tj, R).t - slam::compose(Ti, Tc).t).norm() < 1e-9);
    const slam::PoseMinus m;
    const Eigen::MatrixXd nj = slam::numericJacobianPose([&](const SE3& X) { return slam::relocateCamera(X, Ti, Tc); }, Tj, m);
    const Eigen::MatrixXd ni = slam::numericJacobianPose([&](const SE3& X) { return slam::relocateCamera(Tj, X, Tc); }, Ti, m);
    const Eigen::MatrixXd nc = slam::numericJacobianPose([&](const SE3& X) { return slam::relocateCamera(Tj, Ti, X); }, Tc, m);
    CHECK_THAT(Eigen::MatrixXd(J_j), MatrixNear(nj, 1e-4));
    CHECK_THAT(Eigen::MatrixXd(J_i), MatrixNear(ni, 1e-4));
    CHECK_THAT(Eigen::MatrixXd(J_c), MatrixNear(nc, 1e-4));
  }
}

TEST_CASE("joined covariance equals the numeric linearisation of the whole transformation", "[localmaps][jacobian]") {
  for (const SE3& T_rel : {poses()[2], poses()[4]}) {
    slam::GlobalMap g;
    const Mat6 P_rel = spd(6, 0.01, 0.3);
    const int b1 = g.addBaseFrame(0, T_rel, P_rel, 10, 1.0);
    // B_0 is exact, so B_1's covariance is J_rel P_rel J_rel^T.
    const Eigen::MatrixXd n_rel =
        slam::numericJacobianPose([&](const SE3& X) { return slam::composeBaseFrame(SE3::Identity(), X); }, T_rel,
                                  slam::PoseMinus{});
    CHECK_THAT(Eigen::MatrixXd(g.baseFrame(b1).P), MatrixNear(n_rel * P_rel * n_rel.transpose(), 1e-9));

    slam::LocalMapSummary s;
    s.T_bc = poses()[3];
    s.ids = {4, 9, 11};
    s.p_b = {Vec3(0.5, 0.1, 2.0), Vec3(-1.0, 0.3, 4.0), Vec3(2.0, -0.5, 8.0)};
    s.known = {false, false, false};
    s.P = spd(15, 0.004, 1.1);
    int b2 = -1;
    const slam::JoinReport rep = g.join(b1, s, 20, 2.0, 0.999, &b2);
    REQUIRE(rep.appended == 3);
    REQUIRE(rep.fused == 0);
    REQUIRE(g.dim() == 6 * 3 + 9);

    // The stacked map y(e_b1, e_local) in error coordinates, differentiated numerically.
    const SE3 T_b1 = g.baseFramePose(b1);
    auto f = [&](const Eigen::VectorXd& e) {
      const SE3 B = slam::posePlus(T_b1, e.head<6>());
      const SE3 C = slam::posePlus(s.T_bc, e.segment<6>(6));
      Eigen::VectorXd y(15);
      y.head<6>() = slam::poseMinus(slam::compose(B, C), slam::compose(T_b1, s.T_bc));
      for (int j = 0; j < 3; ++j)
        y.segment<3>(6 + 3 * j) = slam::act(B, s.p_b[static_cast<std::size_t>(j)] + e.segment<3>(12 + 3 * j));
      return y;
    };
    const Eigen::MatrixXd J = slam::numericJacobian(f, Eigen::VectorXd(Eigen::VectorXd::Zero(21)));
    Eigen::MatrixXd Pin = Eigen::MatrixXd::Zero(21, 21);
    Pin.topLeftCorner(6, 6) = g.baseFrame(b1).P;
    Pin.bottomRightCorner(15, 15) = s.P;
    const Eigen::MatrixXd expected_new = J * Pin * J.transpose();
    const Eigen::MatrixXd expected_cross = J.leftCols(6) * g.baseFrame(b1).P;  // new rows x B_1 columns
    CHECK_THAT(Eigen::MatrixXd(g.P().bottomRightCorner(15, 15)), MatrixNear(expected_new, 1e-8));
    CHECK_THAT(Eigen::MatrixXd(g.P().block(12, 6, 15, 6)), MatrixNear(expected_cross, 1e-8));
    // Values: the composed base frame and the transformed points.
    CHECK((g.baseFramePose(b2).t - slam::compose(T_b1, s.T_bc).t).norm() < 1e-12);
    const std::vector<slam::GlobalFeature> F = g.features();
    for (int j = 0; j < 3; ++j)
      CHECK((F[static_cast<std::size_t>(j)].p_g - slam::act(T_b1, s.p_b[static_cast<std::size_t>(j)])).norm() < 1e-12);
  }
}

TEST_CASE("a re-observed feature is fused to the information-weighted mean", "[localmaps][unit]") {
  // Two local maps both on the exact B_0 see feature 7 independently: the fused estimate is
  // C2 (C1 + C2)^-1 p1 + C1 (C1 + C2)^-1 p2 with covariance C1 - C1 (C1 + C2)^-1 C1.
  const Mat3 C1 = spd(3, 0.02, 0.2), C2 = spd(3, 0.05, 2.0);
  const Vec3 p1(1.0, 2.0, 3.0), p2(1.1, 1.9, 3.2);
  auto summary = [](const Vec3& p, const Mat3& C) {
    slam::LocalMapSummary s;
    s.T_bc = pose(Vec3(0.1, 0.2, 0.3), Vec3(1, 0, 0));
    s.ids = {7};
    s.p_b = {p};
    s.known = {false};
    s.P = Eigen::MatrixXd::Zero(9, 9);
    s.P.topLeftCorner(6, 6) = spd(6, 1e-3, 0.5);
    s.P.bottomRightCorner(3, 3) = C;
    return s;
  };
  slam::GlobalMap g;
  int b = -1;
  g.join(0, summary(p1, C1), 5, 0.5, 0.999, &b);
  const slam::JoinReport rep = g.join(0, summary(p2, C2), 9, 0.9, 0.999, &b);
  CHECK(rep.fused == 1);
  CHECK(rep.appended == 0);
  REQUIRE(g.featureCount() == 1);
  const Mat3 W = (C1 + C2).inverse();
  const Vec3 expected = C2 * W * p1 + C1 * W * p2;
  const Mat3 expected_P = C1 - C1 * W * C1;
  const slam::GlobalFeature f = g.features()[0];
  CHECK(f.maps_seen == 2);
  CHECK((f.p_g - expected).norm() < 1e-12);
  CHECK_THAT(Eigen::MatrixXd(f.P), MatrixNear(expected_P, 1e-12));
  CHECK(g.dim() == 3 * 6 + 3);
  // The base frames do not move: they are uncorrelated with the feature here.
  CHECK((g.baseFramePose(1).t - Vec3(1, 0, 0)).norm() < 1e-12);

  // An incompatible second estimate (50 sigma away) is not fused, and its copy is dropped.
  slam::GlobalMap h;
  h.join(0, summary(p1, C1), 5, 0.5, 0.999, &b);
  const slam::JoinReport bad = h.join(0, summary(p1 + Vec3(0, 0, 10.0), C2), 9, 0.9, 0.999, &b);
  CHECK(bad.rejected == 1);
  CHECK(bad.fused == 0);
  REQUIRE(h.featureCount() == 1);
  CHECK((h.features()[0].p_g - p1).norm() < 1e-12);
}

TEST_CASE("fusion through correlated base frames matches a dense constrained update", "[localmaps][unit]") {
  // Map 1 and map 2 both see feature 3; map 2 sits on B_1, so the two copies are correlated
  // through B_1. The result must equal the textbook update with the constraint H x = 0 on the
  // augmented state, formed densely here.
  slam::LocalMapSummary s1;
  s1.T_bc = pose(Vec3(0.0, 0.4, 0.1), Vec3(0.5, 0.0, 2.0));
  s1.ids = {3, 5};
  s1.p_b = {Vec3(1.0, 0.0, 4.0), Vec3(-1.0, 0.5, 3.0)};
  s1.known = {false, false};
  s1.P = spd(12, 0.003, 0.9);
  slam::GlobalMap g;
  int b1 = -1, b2 = -1;
  g.join(0, s1, 10, 1.0, 0.999, &b1);
  const slam::GlobalMap before = g;
  slam::LocalMapSummary s2;
  s2.T_bc = pose(Vec3(0.1, 0.3, 0.0), Vec3(0.4, 0.1, 1.5));
  s2.ids = {3, 8};
  // Feature 3 as map 2 sees it: where map 1 put it, seen from B_1, slightly off.
  s2.p_b = {slam::act(slam::inverse(g.baseFramePose(b1)), g.features()[0].p_g) + Vec3(0.01, -0.02, 0.03),
            Vec3(0.2, 0.2, 5.0)};
  s2.known = {false, false};
  s2.P = spd(12, 0.002, 2.4);

  // Dense reference: augment exactly as join does (checked by the test above), then update.
  slam::GlobalMap aug = before;
  slam::LocalMapSummary s2_renamed = s2;
  s2_renamed.ids = {1003, 8};  // no fusion: the plain augmented state
  aug.join(b1, s2_renamed, 20, 2.0, 0.999, &b2);
  const int n = aug.dim();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);  // error state around the augmented estimate
  const std::vector<slam::GlobalFeature> Fa = aug.features();
  // Features in order: 3 (offset 12), 5 (15), 1003 (24), 8 (27) after the three base frames.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3, n);
  H.block<3, 3>(0, 12).setIdentity();
  H.block<3, 3>(0, 24) = -Mat3::Identity();
  const Vec3 h = Fa[0].p_g - Fa[2].p_g;
  const Eigen::MatrixXd P = aug.P();
  const Eigen::MatrixXd S = H * P * H.transpose();
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  const Eigen::VectorXd dx = K * (-h);
  const Eigen::MatrixXd Pp = P - K * S * K.transpose();

  const slam::JoinReport rep = g.join(b1, s2, 20, 2.0, 0.999, &b2);
  REQUIRE(rep.fused == 1);
  REQUIRE(g.dim() == n - 3);
  std::vector<int> keep;
  for (int i = 0; i < n; ++i)
    if (i < 24 || i >= 27) keep.push_back(i);
  CHECK_THAT(Eigen::MatrixXd(g.P()), MatrixNear(Pp(keep, keep), 1e-10));
  const std::vector<slam::GlobalFeature> F = g.features();
  CHECK((F[0].p_g - (Fa[0].p_g + dx.segment<3>(12))).norm() < 1e-10);
  CHECK((F[2].p_g - (Fa[3].p_g + dx.segment<3>(27))).norm() < 1e-10);
  CHECK((g.baseFramePose(b1).t - (aug.baseFramePose(b1).t + dx.segment<3>(6))).norm() < 1e-10);
}
