// Tests of slam/vislam/vislam_ekf: rejections counted per reason, the bounded map (cap, drop,
// the dropped kept in the output), the new landmark's cross-covariance with the pose, the
// three-row update against a dense four-row Kalman update, and divergence as a reported outcome.
#include <catch2/catch.hpp>
#include <cmath>

#include "slam/vislam/vislam_ekf.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;

namespace {

StereoRig rig() {
  StereoRig r;
  r.fx = r.fy = 500;
  r.cx = 320;
  r.cy = 240;
  r.b = 0.5;
  return r;  // camera = IMU frame
}

Mat6 someP() {
  Vec6 d;
  d << 0.01, 0.02, 0.015, 1e-4, 2e-4, 1.5e-4;
  return d.asDiagonal();
}

StereoFeature feature(int id, const Vec3& m, double sigma = 1.0) { return {id, stereoProject(rig(), SE3::Identity(), m), sigma}; }

}  // namespace

TEST_CASE("vislam ekf: rejections are counted per reason", "[vislam][unit]") {
  VislamOptions o;
  o.max_depth = 50.0;  // min disparity 5 px
  VislamEkf::InitialPose init;
  init.P = someP();
  VislamEkf ekf(rig(), o, init);
  StereoFrame f;
  f.t = 0.1;
  f.features.push_back({1, Vec4(300, 200, 300, 200), 1.0});    // zero disparity
  f.features.push_back({2, Vec4(300, 200, 310, 200), 1.0});    // negative
  f.features.push_back({3, Vec4(300, 200, 297, 200), 1.0});    // 3 px < 5 px: too far
  f.features.push_back({4, Vec4(300, 200, 280, 205), 1.0});    // |vL - vR| = 5 px
  f.features.push_back(feature(5, Vec3(0.5, 0.2, 6.0)));       // good: new landmark
  ekf.process({0.1, 0, f});
  CHECK(ekf.report().rejected.non_positive_disparity == 2);
  CHECK(ekf.report().rejected.too_far == 1);
  CHECK(ekf.report().rejected.vertical_mismatch == 1);
  CHECK(ekf.report().added == 1);
  // The landmark measured 40 px off: the gate rejects it.
  StereoFrame g;
  g.t = 0.2;
  StereoFeature bad = feature(5, Vec3(0.5, 0.2, 6.0));
  bad.z(0) += 40;
  bad.z(2) += 40;
  g.features.push_back(bad);
  ekf.process({0.2, 0, g});
  CHECK(ekf.report().rejected.gated == 1);
  CHECK(ekf.report().matched == 0);
  CHECK(ekf.rejectedTotal().total() == 5);
}

TEST_CASE("vislam ekf: a new landmark's covariance and its cross-covariance with the pose", "[vislam][unit]") {
  VislamOptions o;
  o.error_form = VislamErrorForm::Body;
  VislamEkf::InitialPose init;
  init.P = someP();
  VislamEkf ekf(rig(), o, init);
  StereoFrame f;
  f.t = 0.0;
  const StereoFeature ft = feature(7, Vec3(-1.0, 0.5, 8.0), 0.8);
  f.features.push_back(ft);
  ekf.process({0.0, 0, f});
  REQUIRE(ekf.dim() == 9);
  Mat34 J_z;
  Mat36 J_T;
  stereoTriangulate(rig(), SE3::Identity(), ft.z, &J_z, &J_T);
  const Eigen::MatrixXd P = ekf.covariance();
  CHECK_MATRIX_NEAR(P.block(6, 0, 3, 6), (J_T * someP()), 1e-12);
  CHECK(P.block(6, 0, 3, 6).norm() > 1e-3);
  CHECK_MATRIX_NEAR(P.block(6, 6, 3, 3), (J_T * someP() * J_T.transpose() + 0.64 * J_z * J_z.transpose()), 1e-12);
}

TEST_CASE("vislam ekf: the invariant error form's new landmark, its covariance in the output", "[vislam][unit]") {
  // At T = I the world-frame error equals the body one, and dm = rho + J_m_z dz.
  VislamOptions o;
  o.error_form = VislamErrorForm::Invariant;
  VislamEkf::InitialPose init;
  init.P = someP();
  VislamEkf ekf(rig(), o, init);
  StereoFrame f;
  f.t = 0.0;
  const Vec3 m(-1.0, 0.5, 8.0);
  const StereoFeature ft = feature(7, m, 0.8);
  f.features.push_back(ft);
  ekf.process({0.0, 0, f});
  REQUIRE(ekf.dim() == 9);
  Mat34 J_z;
  Mat36 J_T;
  stereoTriangulate(rig(), SE3::Identity(), ft.z, &J_z, &J_T);
  Mat36 J_inv;
  J_inv << Mat3::Identity(), Mat3::Zero();
  const Eigen::MatrixXd P = ekf.covariance();
  CHECK_MATRIX_NEAR(P.block(6, 0, 3, 6), (J_inv * someP()), 1e-12);
  CHECK_MATRIX_NEAR(P.block(6, 6, 3, 3), (J_inv * someP() * J_inv.transpose() + 0.64 * J_z * J_z.transpose()), 1e-12);
  // The output's additive covariance m + dm - [m]x phi equals the body form's J_T P J_T^T + ..
  const auto lm = ekf.landmarks();
  REQUIRE(lm.size() == 1);
  CHECK_MATRIX_NEAR(lm[0].P_p, (J_T * someP() * J_T.transpose() + 0.64 * J_z * J_z.transpose()), 1e-9);
}

TEST_CASE("vislam ekf: the three-row update equals a dense four-row Kalman update", "[vislam][unit]") {
  VislamOptions o;
  o.mode = VislamMode::Localize;
  o.error_form = VislamErrorForm::Body;
  o.gate_alpha = 0.0;
  o.reset_covariance = false;
  VislamEkf::InitialPose init;
  init.P = someP();
  VislamEkf ekf(rig(), o, init);
  const std::vector<Vec3> pts = {Vec3(1, 0.5, 5), Vec3(-2, -1, 9), Vec3(0.3, 1.5, 3)};
  StereoFrame f;
  f.t = 0.0;
  Eigen::MatrixXd H(12, 6);
  Eigen::VectorXd nu(12);
  for (int i = 0; i < 3; ++i) {
    ekf.addKnownLandmark(i, pts[i]);
    Mat46 J;
    const Vec4 h = stereoProject(rig(), SE3::Identity(), pts[i], &J);
    const Vec4 z = h + Vec4(0.5, -0.3, 0.2, 0.1) * (i + 1);  // vL - vR up to 1.2 px: accepted
    f.features.push_back({i, z, 1.0});
    H.middleRows(4 * i, 4) = J;
    nu.segment(4 * i, 4) = z - h;
  }
  ekf.process({0.0, 0, f});
  REQUIRE(ekf.report().matched == 3);
  const Eigen::MatrixXd S = H * someP() * H.transpose() + Eigen::MatrixXd::Identity(12, 12);
  const Eigen::MatrixXd K = someP() * H.transpose() * S.inverse();  // reference only
  const Eigen::MatrixXd P_post = someP() - K * H * someP();
  CHECK_MATRIX_NEAR(ekf.imuCovariance(), P_post, 1e-12);
  CHECK_CLOSE(lieMinus(ekf.imuPose(), SE3::Identity()), Vec6(K * nu), 1e-12);
}

TEST_CASE("vislam ekf: the map is bounded, stale landmarks leave it and stay in the output", "[vislam][unit]") {
  VislamOptions o;
  o.max_landmarks = 3;
  o.drop_after_frames = 2;
  o.grid_cols = 2;
  o.grid_rows = 1;
  VislamEkf ekf(rig(), o, VislamEkf::InitialPose{});
  StereoFrame f;
  f.t = 0.0;
  // Left half: ids 10, 4; right half: ids 8, 6. One per cell, smallest id: 4 and 6.
  f.features = {feature(10, Vec3(-1, 0, 5)), feature(4, Vec3(-1.5, 0.3, 5)), feature(8, Vec3(1, 0, 5)), feature(6, Vec3(1.2, 0.2, 5))};
  ekf.process({0.0, 0, f});
  CHECK(ekf.stateIds() == std::vector<int>{4, 6});
  f.t = 0.1;
  ekf.process({0.1, 0, f});  // 4 and 6 fused; both cells hold one: the cell tie goes to id 8 (right) vs 10 (left): 8
  CHECK(ekf.stateIds() == std::vector<int>{4, 6, 8});
  StereoFrame empty;
  for (int k = 0; k < 2; ++k) {
    empty.t = 0.2 + 0.1 * k;
    ekf.process({empty.t, 0, empty});
  }
  CHECK(ekf.stateIds().empty());
  CHECK(ekf.dim() == 6);
  const auto lm = ekf.landmarks();
  REQUIRE(lm.size() == 3);
  for (const auto& l : lm) {
    CHECK(l.kind == LandmarkKind::Xyz);
    CHECK(l.euclidean);
    CHECK(l.P_p.trace() > 0.0);
  }
}

TEST_CASE("vislam ekf: non-finite input is a reported divergence, not a crash", "[vislam][unit]") {
  VislamOptions o;
  o.mode = VislamMode::DeadReckoning;
  VislamEkf ekf(rig(), o, VislamEkf::InitialPose{});
  BodyVelocity bv;
  bv.t = 0.0;
  bv.v_b = Vec3(NAN, 0, 0);
  ekf.process({0.0, 0, bv});
  StereoFrame f;
  f.t = 0.1;
  ekf.process({0.1, 0, f});
  CHECK(ekf.health().diverged);
  CHECK_FALSE(ekf.health().reason.empty());
  CHECK_THROWS_WITH(VislamEkf(rig(), [] { VislamOptions b; b.drop_after_frames = 0; return b; }(), VislamEkf::InitialPose{}),
                    Catch::Contains("drop_after_frames"));
}
