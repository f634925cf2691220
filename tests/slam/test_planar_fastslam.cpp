// FastSLAM 2.0 on the plane (slam/planar/fastslam): the proposal against the Kalman step of
// numeric Jacobians at hard points, the filter with zero control noise and against the EKF
// over one step, determinism, resampling, and its consistency on Huang's circles (fixed seeds;
// docs/planar-slam.md, section 12).
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/fastslam.hpp"
#include "slam/planar/huang_circle.hpp"
#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "slam/planar/range_bearing.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/planar_test_util.hpp"

using slam::Mat2;
using slam::Mat23;
using slam::Mat3;
using slam::Vec2;
using slam::Vec3;

namespace {

using slam_test::WrapMinus;

Mat3 poseCov() {
  Mat3 P;
  P << 0.02, 0.004, 0.001, 0.004, 0.015, -0.002, 0.001, -0.002, 0.003;
  return P;
}

}  // namespace

TEST_CASE("the FastSLAM proposal is the Kalman step of the numeric observation Jacobians", "[planar][jacobian]") {
  // One observation of one landmark: mean = x + K nu, cov = (I - K H_x) Sigma with
  // K = Sigma H_x^T S^-1, S = H_x Sigma H_x^T + H_l P_l H_l^T + R, all Jacobians numeric
  // (bearing wrapped), at headings 0, +-pi, pi - 1e-9 and landmarks ahead, behind (bearing
  // pi), to the side and at 0.5 m.
  const Mat2 R = Vec2(0.01, 0.003).asDiagonal();
  Mat2 P_l;
  P_l << 0.05, 0.01, 0.01, 0.03;
  for (double phi : {0.0, 1e-7, M_PI, -M_PI, M_PI - 1e-9, 2.2})
    for (const Vec2& q : {Vec2(3.0, 0.0), Vec2(-2.0, 0.0), Vec2(0.0, 1.5), Vec2(0.5, 0.0), Vec2(2.0, -1.0)}) {
      const Vec3 x(1.0, -0.5, phi);
      slam::FastSlamLandmark l;
      l.mean = x.head<2>() + slam::rotation2(phi) * q;
      l.cov = P_l;
      const Vec2 z = slam::rangeBearing(x, l.mean) + Vec2(0.05, -0.03);
      const Eigen::MatrixXd Hx = slam::numericJacobian(
          [&](const Vec3& xx) { return slam::rangeBearing(xx, l.mean); }, x, 3, slam::EuclideanPlus{}, WrapMinus{1});
      const Eigen::MatrixXd Hl = slam::numericJacobian(
          [&](const Vec2& ll) { return slam::rangeBearing(x, ll); }, l.mean, 2, slam::EuclideanPlus{}, WrapMinus{1});
      const Eigen::Matrix2d S = Hx * poseCov() * Hx.transpose() + Hl * P_l * Hl.transpose() + R;
      const Eigen::MatrixXd K = poseCov() * Hx.transpose() * S.inverse();  // 2 x 2: test reference only
      const Vec2 nu = slam::rangeBearingInnovation(z, slam::rangeBearing(x, l.mean));
      Vec3 mean = x + K * nu;
      mean(2) = slam::wrapAngle(mean(2));
      const Mat3 cov = (Mat3::Identity() - K * Hx) * poseCov();
      const double log_lik = -0.5 * nu.dot(S.inverse() * nu) - 0.5 * std::log(S.determinant()) - std::log(2.0 * M_PI);

      const slam::FastSlamProposal p = slam::fastSlamProposal(x, poseCov(), {z}, {&l}, R);
      INFO("phi " << phi << " q " << q.transpose());
      const Vec3 dmean(p.mean(0) - mean(0), p.mean(1) - mean(1), slam::wrapAngle(p.mean(2) - mean(2)));
      CHECK(dmean.norm() < 1e-8);
      CHECK_MATRIX_NEAR(p.cov, cov, 1e-8);
      CHECK(p.log_likelihood == Approx(log_lik).epsilon(1e-7));
      CHECK(p.mean(2) > -M_PI);
      CHECK(p.mean(2) <= M_PI);
    }
  // A singular (rank-2) prior is allowed and stays positive semi-definite.
  Mat3 Q = Mat3::Zero();
  Q.topLeftCorner<2, 2>() = Vec2(0.01, 0.0).asDiagonal();
  Q(2, 2) = 0.001;
  slam::FastSlamLandmark l{Vec2(3.0, 1.0), P_l};
  const slam::FastSlamProposal p = slam::fastSlamProposal(Vec3::Zero(), Q, {Vec2(3.2, 0.3)}, {&l}, R);
  CHECK(Eigen::SelfAdjointEigenSolver<Mat3>(p.cov).eigenvalues().minCoeff() > -1e-15);
  CHECK(std::isfinite(p.log_likelihood));
}

TEST_CASE("FastSLAM with zero control noise keeps every particle on the noise-free odometry", "[planar][unit]") {
  // Exact increments with Q_d = 0: the proposal has no spread, every particle stays on the
  // true path whatever the (noisy) observations say, and the pose covariance is zero.
  slam::HuangCircleConfig c;
  slam::HuangCircleRun sim(c, 4, 0);
  slam::FastSlamOptions o;
  o.particles = 500;
  o.sigma_range = c.sigma_range;
  o.sigma_bearing = c.sigma_bearing;
  slam::FastSlam f(o, slam::Rng(4, 0, "planar/fastslam"));
  f.observe(sim.observe());
  for (int k = 0; k < 300; ++k) {
    sim.advance();
    f.propagate(slam::unicycleIncrement(c.v, c.w, c.dt), Mat3::Zero());
    f.observe(sim.observe());
  }
  const Vec3 e = sim.truePose() - f.pose();
  CHECK(e.head<2>().norm() < 1e-9);
  CHECK(std::abs(slam::wrapAngle(e(2))) < 1e-12);
  CHECK(f.poseCovariance().cwiseAbs().maxCoeff() < 1e-20);
  // The landmarks are mapped from an exact pose: their mixture NEES is chi-square(2)-sized.
  REQUIRE(f.landmarkIds().size() >= 10);
  for (int id : f.landmarkIds()) {
    const Vec2 d = sim.landmarks()[static_cast<std::size_t>(id)] - f.landmark(id);
    CHECK(d.dot(f.landmarkCovariance(id).ldlt().solve(d)) < 20.0);  // chi2_2 survival 4.5e-5
  }
}

TEST_CASE("one FastSLAM step agrees with the EKF in the linear regime", "[planar][statistical]") {
  // From a known pose with three mapped landmarks, one propagation (full-rank, small Q) and one
  // observation of the three: the particles' mean and covariance estimate the EKF posterior.
  // 20000 particles, seed 11: mean within 4 standard errors, covariance within 6 % (its
  // relative standard error is about sqrt(2 / N) = 1 %).
  const std::vector<Vec2> L = {Vec2(3.0, 1.0), Vec2(1.0, -2.5), Vec2(-2.0, 2.0)};
  const Vec3 x0(0.3, -0.2, 0.4);
  const Vec3 d(0.2, 0.01, 0.02);
  Mat3 Q;
  Q << 4e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4;
  std::vector<slam::RangeBearingObservation> z0, z1;
  const Vec3 x1 = slam::odometryMotion(x0, d);
  for (int i = 0; i < 3; ++i) {
    z0.push_back({i, slam::rangeBearing(x0, L[static_cast<std::size_t>(i)])});
    z1.push_back({i, slam::rangeBearing(x1, L[static_cast<std::size_t>(i)]) + Vec2(0.05, -0.01 * (i - 1))});
  }
  slam::PlanarEkfOptions eo;
  eo.initial_pose = x0;
  eo.sigma_range = 0.1;
  eo.sigma_bearing = 0.02;
  slam::PlanarEkfSlam ekf(eo);
  ekf.observe(z0);
  ekf.propagate(d, Q);
  ekf.observe(z1);
  slam::FastSlamOptions fo;
  fo.particles = 20000;
  fo.initial_pose = x0;
  fo.sigma_range = 0.1;
  fo.sigma_bearing = 0.02;
  slam::FastSlam fs(fo, slam::Rng(11, 0, "planar/fastslam"));
  fs.observe(z0);
  fs.propagate(d, Q);
  const slam::FastSlamUpdateReport rep = fs.observe(z1);
  CHECK(rep.updated == 3);
  // Every particle has the same prior and map, so the weights stay equal: no resampling.
  CHECK(rep.effective_sample_size == Approx(fo.particles).epsilon(1e-9));
  const Mat3 P = ekf.poseCovariance();
  const Vec3 dm = fs.pose() - ekf.pose();
  for (int i = 0; i < 3; ++i) CHECK(std::abs(dm(i)) < 4.0 * std::sqrt(P(i, i) / fo.particles));
  const Mat3 Pf = fs.poseCovariance();
  INFO("EKF P\n" << P << "\nFastSLAM P\n" << Pf);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) CHECK(std::abs(Pf(i, j) - P(i, j)) < 0.06 * std::sqrt(P(i, i) * P(j, j)));
  // The landmarks' mixture covariance against the EKF's marginal.
  for (int id = 0; id < 3; ++id) {
    const Mat2 Pl = ekf.landmarkCovariance(id);
    const Mat2 Pfl = fs.landmarkCovariance(id);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) CHECK(std::abs(Pfl(i, j) - Pl(i, j)) < 0.06 * std::sqrt(Pl(i, i) * Pl(j, j)));
  }
}

TEST_CASE("FastSLAM is deterministic in its generator and resamples when the sample size drops",
          "[planar][unit]") {
  slam::HuangCircleConfig c;
  const auto run = [&](std::uint64_t filter_seed, double threshold, int* resamplings) {
    slam::HuangCircleRun sim(c, 2, 0);
    slam::FastSlamOptions o;
    o.particles = 50;
    o.resample_threshold = threshold;
    o.sigma_range = c.sigma_range;
    o.sigma_bearing = c.sigma_bearing;
    slam::FastSlam f(o, slam::Rng(filter_seed, 0, "planar/fastslam"));
    f.observe(sim.observe());
    for (int k = 0; k < 100; ++k) {
      const slam::PlanarOdometry odo = sim.advance();
      f.propagate(odo.d, odo.cov);
      const slam::FastSlamUpdateReport rep = f.observe(sim.observe());
      if (rep.resampled) {
        CHECK(rep.effective_sample_size < threshold * o.particles);
        for (const auto& p : f.particles()) CHECK(p.weight == 1.0 / o.particles);
      }
      double sum = 0.0;
      for (const auto& p : f.particles()) sum += p.weight;
      CHECK(sum == Approx(1.0).epsilon(1e-12));
    }
    *resamplings = f.resamplings();
    return f.pose();
  };
  int r1 = 0, r2 = 0, r3 = 0, r4 = 0;
  const Vec3 a = run(5, 0.5, &r1);
  const Vec3 b = run(5, 0.5, &r2);
  const Vec3 other = run(6, 0.5, &r3);
  run(5, 1.0, &r4);
  CHECK(a == b);  // bit-identical
  CHECK(r1 == r2);
  CHECK(a != other);
  CHECK(r1 > 0);
  CHECK(r4 > r1);  // threshold 1 resamples at (almost) every update
}

TEST_CASE("FastSLAM refuses bad options", "[planar][unit]") {
  const auto fails = [](auto edit, const char* what) {
    slam::FastSlamOptions o;
    edit(o);
    try {
      slam::FastSlam f(o, slam::Rng(1));
      FAIL("no exception for " << what);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains(what));
    }
  };
  fails([](slam::FastSlamOptions& o) { o.particles = 0; }, "particles");
  fails([](slam::FastSlamOptions& o) { o.resample_threshold = 0.0; }, "resample_threshold");
  fails([](slam::FastSlamOptions& o) { o.sigma_range = 0.0; }, "sigma_range");
  fails([](slam::FastSlamOptions& o) { o.initial_covariance(0, 0) = -1.0; }, "initial_covariance");
  slam::FastSlam f(slam::FastSlamOptions{}, slam::Rng(1));
  CHECK_THROWS_AS(f.observe({{-1, Vec2(1.0, 0.0)}}), std::invalid_argument);
  CHECK_THROWS_AS(f.observe({{3, Vec2(1.0, 0.0)}, {3, Vec2(1.0, 0.1)}}), std::invalid_argument);
}

TEST_CASE("Huang's circles, 10 runs x 150 steps: FastSLAM 2.0 with 300 particles is consistent before the loop "
          "closes",
          "[planar][statistical]") {
  // Seed 1 (measured: in band 0.980 of 149 steps, band [1.679, 4.698], mean ANEES 3.14; seed 2:
  // 1.000, 3.08; seed 3: 0.913, 3.68). The loop closes at step 251; after it FastSLAM's
  // ANEES leaves the band (docs/planar-slam.md, section 12), which this test does not cover.
  slam::HuangCircleConfig c;
  c.steps = 150;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 10;
  mc.seed = 1;
  slam::FastSlamOptions fo;
  fo.particles = 300;
  const auto fs = slam::runHuangMonteCarloFastSlam(c, fo, mc);
  const auto ideal = slam::runHuangMonteCarlo(c, slam::Linearisation::Ideal, mc);
  INFO("FastSLAM in band " << fs.fraction_in_band << " mean ANEES " << fs.mean_anees << " RMSE "
                           << fs.mean_rmse_position << " m (ideal EKF " << ideal.mean_rmse_position << " m)");
  CHECK(fs.estimator == "fastslam");
  CHECK(fs.defined_steps == 149);
  CHECK(fs.fraction_in_band >= 0.9);
  CHECK(fs.mean_anees < 3.6);
  CHECK(fs.mean_anees > 2.4);
  CHECK(fs.mean_rmse_position < 1.3 * ideal.mean_rmse_position);
}

TEST_CASE("Huang's circles, 20 runs x 500 steps: FastSLAM 2.0 with 1000 particles is consistent until the loop "
          "closes and optimistic after it",
          "[planar][statistical][slow]") {
  // Seed 3 (docs/planar-slam.md, section 12.4; band [2.024, 4.165]). Measured: steps 2-200 in
  // band 0.990, steps 260-500 above the band 1.000. About 20 s.
  slam::HuangCircleConfig c;
  c.steps = 500;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 20;
  mc.seed = 3;
  slam::FastSlamOptions fo;
  fo.particles = 1000;
  const auto r = slam::runHuangMonteCarloFastSlam(c, fo, mc);
  int in_before = 0, above_after = 0;
  for (int k = 2; k <= 200; ++k)
    in_before += r.anees[static_cast<std::size_t>(k)] >= r.band_low && r.anees[static_cast<std::size_t>(k)] <= r.band_high;
  for (int k = 260; k <= 500; ++k) above_after += r.anees[static_cast<std::size_t>(k)] > r.band_high;
  INFO("steps 2-200 in band " << in_before / 199.0 << ", steps 260-500 above " << above_after / 241.0);
  CHECK(in_before / 199.0 >= 0.9);
  CHECK(above_after / 241.0 >= 0.8);
}
