// 1-point RANSAC (slam/ekf/one_point_ransac.hpp): the number of hypotheses; on a linear
// problem the two updates together equal the batch EKF update of the same measurements, and
// planted outliers inside the gate are rejected while gating alone fuses them; in MonoSLAM, one
// frame of a camera with an uncertain prior and planted outliers: RANSAC fuses exactly the
// inliers, gating alone accepts the outliers; the hypotheses come from the filter's seeded
// stream (same seed, same result).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "slam/ekf/ekf_update.hpp"
#include "slam/ekf/one_point_ransac.hpp"
#include "slam/geometry/se3.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "slam/util/chi_square.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"

using namespace slam;

TEST_CASE("1-point RANSAC: number of hypotheses from the inlier ratio", "[ekf][unit]") {
  // ceil(log(1 - p) / log(1 - e)): e = 0.7, p = 0.99: log(0.01)/log(0.3) = 3.82 -> 4.
  CHECK(onePointHypotheses(0.7, 0.99, 100) == 4);
  CHECK(onePointHypotheses(0.5, 0.99, 100) == 7);    // 6.64
  CHECK(onePointHypotheses(0.1, 0.99, 100) == 44);   // 43.7
  CHECK(onePointHypotheses(0.01, 0.99, 100) == 100);  // 458, capped
  CHECK(onePointHypotheses(1.0, 0.99, 100) == 1);
  CHECK(onePointHypotheses(0.0, 0.99, 100) == 100);
  CHECK(onePointHypotheses(0.999999, 0.99, 100) == 1);
}

namespace {

// A linear problem: a 2-D offset x (prior N(x0, 20^2 I) px^2) and one 2-D "landmark" block per
// measurement (prior sd 0.5 px), z_k = x + l_k + noise (sd 1 px). The 2-D offset is what
// every measurement shares, as the camera is in MonoSLAM.
struct LinearProblem {
  EkfState state{64};
  BlockId offset = -1;
  std::vector<BlockId> landmark;
  std::vector<Eigen::Vector2d> z;
  std::vector<bool> outlier;
  Eigen::Vector2d x_true;

  LinearProblem(int inliers, int outliers, std::uint64_t seed) {
    Rng rng(seed);
    x_true = Eigen::Vector2d(3.0, -4.0);
    const Eigen::Vector2d x0 = x_true + 20.0 * Eigen::Vector2d(rng.normal(), rng.normal());
    offset = state.addBlock(0, x0, 400.0 * Eigen::Matrix2d::Identity());
    const int n = inliers + outliers;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d l_true(10.0 * k, -5.0 * k);
      const Eigen::Vector2d l0 = l_true + 0.5 * Eigen::Vector2d(rng.normal(), rng.normal());
      landmark.push_back(state.addBlock(1, l0, 0.25 * Eigen::Matrix2d::Identity()));
      // Outliers every few measurements, 25-35 px off: inside the gate of the wide prior
      // (chi-square 30^2 / 401 = 2.2 < 13.8) and far outside once x is known to ~1 px.
      const bool out = k % (n / std::max(outliers, 1)) == 1 && static_cast<int>(std::count(outlier.begin(), outlier.end(), true)) < outliers;
      outlier.push_back(out);
      Eigen::Vector2d zk = x_true + l_true + Eigen::Vector2d(rng.normal(), rng.normal());
      if (out) {
        const double a = 2.0 * M_PI * rng.uniform();
        zk += rng.uniform(25.0, 35.0) * Eigen::Vector2d(std::cos(a), std::sin(a));
      }
      z.push_back(zk);
    }
  }
  Measurement measure(const EkfState& s, int k, bool jacobians) const {
    Measurement m;
    m.innovation = z[static_cast<std::size_t>(k)] - s.segment(offset) - s.segment(landmark[static_cast<std::size_t>(k)]);
    m.R = Eigen::Matrix2d::Identity();
    if (jacobians)
      m.H = {{offset, 0, Eigen::MatrixXd::Identity(2, 2)}, {landmark[static_cast<std::size_t>(k)], 0, Eigen::MatrixXd::Identity(2, 2)}};
    return m;
  }
  MeasurementPredictor predictor() const {
    return [this](const EkfState& s, int k, bool jac, Measurement* m) {
      *m = measure(s, k, jac);
      return true;
    };
  }
  std::vector<Measurement> all() const {
    std::vector<Measurement> out;
    for (std::size_t k = 0; k < z.size(); ++k) out.push_back(measure(state, static_cast<int>(k), true));
    return out;
  }
};

UpdateOptions gate999() {
  UpdateOptions u;
  u.gate_by_dof = {0.0, 0.0, chiSquare2Quantile(0.999)};
  return u;
}

}  // namespace

TEST_CASE("1-point RANSAC without outliers equals the batch EKF update on a linear problem", "[ekf][unit]") {
  // Linear model: the low-innovation update followed by the rescue update (the rest, predicted
  // from the updated state) is the sequential form of the batch update, so x and P agree to
  // rounding, and the two NIS add up to the batch NIS.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    LinearProblem a(20, 0, seed), b(20, 0, seed);
    const UpdateReport batch = ekfUpdate(a.state, a.all(), gate999());
    REQUIRE(batch.accepted == 20);
    Rng rng(seed, 0, "ransac test");
    OnePointRansacOptions o;
    o.rescue_probability = 0.999999;  // every inlier rescued (no outliers here)
    const OnePointRansacReport r = onePointRansacUpdate(b.state, 20, b.predictor(), o, gate999(), rng);
    INFO("seed " << seed << ": low " << r.low_innovation << ", rescued " << r.rescued << ", hypotheses " << r.hypotheses);
    REQUIRE(r.ok);
    CHECK(r.low_innovation + r.rescued == 20);
    CHECK(r.low_innovation >= 10);
    CHECK(r.rescued >= 1);  // the threshold of 2 px leaves some for the rescue (at sd ~1.2 px)
    CHECK_THAT(Eigen::MatrixXd(b.state.x()), slam_test::MatrixNear(Eigen::MatrixXd(a.state.x()), 1e-9));
    CHECK_THAT(Eigen::MatrixXd(b.state.P()), slam_test::MatrixNear(Eigen::MatrixXd(a.state.P()), 1e-9));
    CHECK(r.nis == Approx(batch.nis).epsilon(1e-9));
    CHECK(r.nis_dof == batch.nis_dof);
  }
}

TEST_CASE("1-point RANSAC rejects planted outliers inside the gate, which gating alone fuses", "[ekf][unit]") {
  // 24 inliers and 6 outliers 25-35 px off, all inside the 0.999 gate of the 20 px prior.
  // Seeds 1-10: RANSAC fuses exactly the inliers and ends near the truth (|x - x_true| within
  // 4 sd of its posterior), losing at most one inlier a seed; gating fuses every outlier and
  // ends more than 4 sd away in at least 8 of the 10 (the outliers' directions are random, so
  // they may partly cancel).
  int gating_far = 0, inliers_lost_total = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    LinearProblem g(24, 6, seed), r(24, 6, seed);
    REQUIRE(std::count(g.outlier.begin(), g.outlier.end(), true) == 6);
    const UpdateReport gr = ekfUpdate(g.state, g.all(), gate999());
    Rng rng(seed, 0, "ransac test");
    const OnePointRansacReport rr = onePointRansacUpdate(r.state, 30, r.predictor(), OnePointRansacOptions{}, gate999(), rng);
    INFO("seed " << seed << ": gating accepted " << gr.accepted << "; ransac low " << rr.low_innovation << " rescued "
                 << rr.rescued << " hypotheses " << rr.hypotheses);
    REQUIRE(rr.ok);
    int outliers_gating = 0, inliers_lost = 0;
    for (int k = 0; k < 30; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (g.outlier[i] && gr.accepted_flags[i]) ++outliers_gating;
      if (r.outlier[i]) CHECK_FALSE(rr.accepted_flags[i]);
      if (!r.outlier[i] && !rr.accepted_flags[i]) ++inliers_lost;
    }
    CHECK(outliers_gating == 6);
    CHECK(inliers_lost <= 1);
    inliers_lost_total += inliers_lost;
    // The adaptive number: at least what the best support's inlier ratio asks for, far below the cap.
    const double ratio = static_cast<double>(rr.low_innovation) / (30 - rr.gated);
    CHECK(rr.hypotheses >= onePointHypotheses(ratio, 0.99, 100));
    CHECK(rr.hypotheses <= 25);
    auto distance = [](const LinearProblem& p) {
      const Eigen::Vector2d e = p.x_true - p.state.segment(p.offset);
      const Eigen::Matrix2d P = p.state.P().block(0, 0, 2, 2);
      return std::sqrt(e.dot(P.ldlt().solve(e)));
    };
    CHECK(distance(r) < 4.0);
    if (distance(g) > 4.0) ++gating_far;
  }
  CHECK(gating_far >= 8);
  INFO("inliers lost " << inliers_lost_total << " of 240");
  CHECK(inliers_lost_total <= 8);  // measured 4: the rescue's 0.99 test on the tail beyond the threshold
}

namespace {

// One MonoSLAM frame: 36 known points 3-6 m in front of a camera whose prior is 3 cm / 0.6 deg
// (about 5 px at these depths), the true pose a draw from that prior; measurements with 1 px
// noise, and outliers planted 12-16 px from the true projections of every sixth point (inside
// the 0.999 gate of the prior's S of about 30 px^2 per axis).
struct OneFrame {
  Pinhole cam;
  SE3 T_true;
  MonoSlam::InitialCamera ic;
  std::vector<Eigen::Vector3d> points;
  Frame frame;
  std::set<int> outliers;

  explicit OneFrame(std::uint64_t seed) {
    Rng rng(seed, 0, "ransac frame");
    T_true.R = Eigen::Matrix3d::Identity();
    T_true.t = Eigen::Vector3d(0.1, -0.2, 0.0);
    ic.sigma_position = 0.03;
    ic.sigma_orientation = 0.01;
    Vec6 d;
    for (int i = 0; i < 3; ++i) d(i) = ic.sigma_position * rng.normal(), d(3 + i) = ic.sigma_orientation * rng.normal();
    ic.T_wc = posePlus(T_true, -d);
    ic.v_w.setZero();
    ic.omega_c.setZero();
    frame.index = 0;
    for (int i = 0; i < 36; ++i) {
      const Eigen::Vector3d p_c(-1.5 + 3.0 * (i % 6) / 5.0 + 0.05 * rng.normal(), -1.0 + 2.0 * (i / 6) / 5.0,
                                3.0 + 3.0 * rng.uniform());
      points.push_back(T_true.R * p_c + T_true.t);
      Eigen::Vector2d uv = projectWorld(cam, T_true, points.back()) + Eigen::Vector2d(rng.normal(), rng.normal());
      if (i % 6 == 3) {
        const double a = 2.0 * M_PI * rng.uniform();
        uv += rng.uniform(12.0, 16.0) * Eigen::Vector2d(std::cos(a), std::sin(a));
        outliers.insert(i);
      }
      frame.features.push_back({i, uv, 1.0});
    }
  }
  MonoSlam filter(MonoSlamOptions::UpdateMethod method, std::uint64_t ransac_seed) const {
    MonoSlamOptions o;
    o.update_method = method;
    o.ransac_seed = ransac_seed;
    o.min_matched = 0;  // no new features: the frame is about the update
    MonoSlam f(cam, o, ic);
    for (std::size_t i = 0; i < points.size(); ++i) f.addKnownLandmark(static_cast<int>(i), points[i], 1e-8 * Eigen::Matrix3d::Identity());
    return f;
  }
};

double poseDistance(const MonoSlam& f, const SE3& T_true) {
  const CameraEstimate c = f.camera();
  const Vec6 e = poseMinus(T_true, c.T_wc);
  return std::sqrt(e.dot(c.P_pose.ldlt().solve(e)));
}

}  // namespace

TEST_CASE("MonoSLAM one frame with planted outliers: 1-point RANSAC fuses exactly the inliers, gating the outliers too",
          "[monoslam][unit]") {
  // Seeds 1-10 of the scene, RANSAC stream seed 7. The outliers' chi-square at the prior is
  // below the gate's 13.8, so gating fuses most of them and its pose ends outside the 0.999
  // region of its covariance (6-dof Mahalanobis distance above 4.74) in at least 8 of the 10;
  // RANSAC rejects every outlier and its pose is inside that region in every seed. It also
  // loses inliers (the rescue's 0.99 test applied to the tail that missed the 2 px threshold of
  // a one-point hypothesis): measured 12 of 300 over the ten seeds, at most 24 allowed.
  int gating_far = 0, inliers_lost_total = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const OneFrame s(seed);
    MonoSlam g = s.filter(MonoSlamOptions::UpdateMethod::Gating, 7);
    MonoSlam r = s.filter(MonoSlamOptions::UpdateMethod::OnePointRansac, 7);
    g.update(s.frame);
    r.update(s.frame);
    REQUIRE_FALSE(g.diverged());
    REQUIRE_FALSE(r.diverged());
    const std::set<int> g_rej(g.report().rejected.begin(), g.report().rejected.end());
    const std::set<int> r_rej(r.report().rejected.begin(), r.report().rejected.end());
    int g_outliers_fused = 0;
    for (int id : s.outliers) g_outliers_fused += g_rej.count(id) ? 0 : 1;
    INFO("seed " << seed << ": gating fused " << g.report().matched << " (outliers " << g_outliers_fused
                 << "), distance " << poseDistance(g, s.T_true) << "; ransac fused " << r.report().matched
                 << " in " << r.report().hypotheses << " hypotheses, distance " << poseDistance(r, s.T_true));
    CHECK(g_outliers_fused >= 4);
    int r_inliers_lost = 0;
    for (int id : s.outliers) CHECK(r_rej.count(id) == 1);
    for (int id : r_rej) r_inliers_lost += s.outliers.count(id) ? 0 : 1;
    inliers_lost_total += r_inliers_lost;
    CHECK(r.report().matched == 30 - r_inliers_lost);
    CHECK(r.report().gated == 6 + r_inliers_lost);
    CHECK(r.report().hypotheses >= 1);
    CHECK(r.report().hypotheses <= 40);
    // 6-dof Mahalanobis distance against the 0.999 quantile of chi-square(6), 22.46.
    const double limit = std::sqrt(chiSquareQuantile(0.999, 6));
    CHECK(poseDistance(r, s.T_true) < limit);
    if (poseDistance(g, s.T_true) > limit) ++gating_far;
  }
  CHECK(gating_far >= 8);
  INFO("inliers lost " << inliers_lost_total << " of 300");
  CHECK(inliers_lost_total <= 24);
}

TEST_CASE("MonoSLAM 1-point RANSAC: the hypotheses come from the filter's seeded stream", "[monoslam][unit]") {
  // The same seed gives bit-identical states; the stream is the only randomness (a filter with
  // another seed draws other hypotheses, here with the same outcome, as it should be on a
  // clear frame).
  const OneFrame s(3);
  MonoSlam a = s.filter(MonoSlamOptions::UpdateMethod::OnePointRansac, 11);
  MonoSlam b = s.filter(MonoSlamOptions::UpdateMethod::OnePointRansac, 11);
  MonoSlam c = s.filter(MonoSlamOptions::UpdateMethod::OnePointRansac, 12);
  a.update(s.frame);
  b.update(s.frame);
  c.update(s.frame);
  CHECK((a.state().x().array() == b.state().x().array()).all());
  CHECK((a.state().P().array() == b.state().P().array()).all());
  CHECK(a.report().hypotheses == b.report().hypotheses);
  CHECK(a.report().rejected == c.report().rejected);
}
