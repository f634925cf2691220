// The planar EKF-SLAM filter (slam/planar/planar_ekf_slam): one step against the dense EKF
// equations, the linearisation rules of each policy, the observability of each linearised
// system, and the consistency of the four filters on Huang's circles (fixed seeds).
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <memory>
#include <stdexcept>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/huang_circle.hpp"
#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "slam/planar/planar_observability.hpp"
#include "slam/planar/range_bearing.hpp"
#include "slam/util/chi_square.hpp"
#include "tests/slam/matrix_match.hpp"

using slam::Linearisation;
using slam::Mat2;
using slam::Mat23;
using slam::Mat3;
using slam::Vec2;
using slam::Vec3;

namespace {

const Linearisation kAll[] = {Linearisation::Standard, Linearisation::Ideal, Linearisation::FirstEstimates,
                              Linearisation::ObservabilityConstrained};

Mat3 smallCovariance() {
  Mat3 P;
  P << 0.04, 0.01, 0.002, 0.01, 0.03, -0.001, 0.002, -0.001, 0.01;
  return P;
}

Eigen::Matrix<double, 5, 3> nullBasis(const Vec2& p_R, const Vec2& p_L) {
  Eigen::Matrix<double, 5, 3> N = Eigen::Matrix<double, 5, 3>::Zero();
  N.block<2, 2>(0, 0).setIdentity();
  N.block<2, 1>(0, 2) = slam::perpMatrix() * p_R;
  N(2, 2) = 1.0;
  N.block<2, 2>(3, 0).setIdentity();
  N.block<2, 1>(3, 2) = slam::perpMatrix() * p_L;
  return N;
}

}  // namespace

TEST_CASE("a planar EKF-SLAM step equals the dense EKF equations", "[planar][unit]") {
  slam::PlanarEkfOptions o;
  o.initial_pose = Vec3(1.0, 2.0, 3.0);
  o.initial_covariance = smallCovariance();
  o.sigma_range = 0.1;
  o.sigma_bearing = 0.05;
  slam::PlanarEkfSlam f(o);
  const Mat2 R = Vec2(0.01, 0.0025).asDiagonal();
  // Step 0: landmark 7 initialised.
  const Vec2 z7(2.0, 0.3);
  f.observe({{7, z7}});
  Mat23 J_l_x;
  Mat2 J_l_z;
  const Vec2 l7 = slam::landmarkFromRangeBearing(o.initial_pose, z7, &J_l_x, &J_l_z);
  Eigen::VectorXd x(5);
  x << o.initial_pose, l7;
  Eigen::MatrixXd P(5, 5);
  P.topLeftCorner<3, 3>() = o.initial_covariance;
  P.block<2, 3>(3, 0) = J_l_x * o.initial_covariance;
  P.block<3, 2>(0, 3) = P.block<2, 3>(3, 0).transpose();
  P.block<2, 2>(3, 3) = J_l_x * o.initial_covariance * J_l_x.transpose() + J_l_z * R * J_l_z.transpose();
  CHECK_MATRIX_NEAR(f.state().x(), x, 1e-14);
  CHECK_MATRIX_NEAR(f.state().P(), P, 1e-14);
  // Step 1: propagate, then landmark 7 again and landmark 2 for the first time.
  const Vec3 d(0.2, 0.01, 0.05);
  Mat3 Q = Mat3::Zero();
  Q.diagonal() << 1e-4, 2e-5, 3e-4;
  f.propagate(d, Q);
  Mat3 F, G;
  const Vec3 xr = slam::odometryMotion(x.head<3>(), d, &F, &G);
  x.head<3>() = xr;
  Eigen::MatrixXd Ff = Eigen::MatrixXd::Identity(5, 5);
  Ff.topLeftCorner<3, 3>() = F;
  P = (Ff * P * Ff.transpose()).eval();
  P.topLeftCorner<3, 3>() += G * Q * G.transpose();
  const Vec2 z2(3.0, -1.0), z7b(1.9, 0.25);
  f.observe({{7, z7b}, {2, z2}});
  // Dense: augment landmark 2 at the propagated pose, then update with landmark 7.
  const Vec2 l2 = slam::landmarkFromRangeBearing(xr, z2, &J_l_x, &J_l_z);
  Eigen::VectorXd xa(7);
  xa << x, l2;
  Eigen::MatrixXd Pa = Eigen::MatrixXd::Zero(7, 7);
  Pa.topLeftCorner<5, 5>() = P;
  Pa.block<2, 5>(5, 0) = J_l_x * P.topRows<3>();
  Pa.block<5, 2>(0, 5) = Pa.block<2, 5>(5, 0).transpose();
  Pa.block<2, 2>(5, 5) = J_l_x * P.topLeftCorner<3, 3>() * J_l_x.transpose() + J_l_z * R * J_l_z.transpose();
  Mat23 H_R;
  Mat2 H_L;
  const Vec2 zp = slam::rangeBearing(xr, xa.segment<2>(3), &H_R, &H_L);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, 7);
  H.leftCols<3>() = H_R;
  H.middleCols<2>(3) = H_L;
  const Eigen::MatrixXd S = H * Pa * H.transpose() + Eigen::MatrixXd(R);
  const Eigen::MatrixXd K = Pa * H.transpose() * S.inverse();
  xa += K * slam::rangeBearingInnovation(z7b, zp);
  Pa = ((Eigen::MatrixXd::Identity(7, 7) - K * H) * Pa).eval();
  xa(2) = slam::wrapAngle(xa(2));
  REQUIRE(f.state().dim() == 7);
  CHECK_MATRIX_NEAR(f.state().x(), xa, 1e-12);
  CHECK_MATRIX_NEAR(f.state().P(), Pa, 1e-12);
  CHECK(f.landmarkIds() == std::vector<int>{7, 2});
  CHECK_MATRIX_NEAR(f.landmark(2), xa.segment<2>(5), 1e-12);
}

TEST_CASE("each linearisation policy evaluates Phi and H where its rule says", "[planar][jacobian]") {
  slam::HuangCircleConfig c;
  c.steps = 40;
  for (Linearisation lin : kAll) {
    INFO(slam::linearisationName(lin));
    slam::HuangCircleRun sim(c, 11, 0);
    slam::PlanarEkfOptions o;
    o.linearisation = lin;
    o.sigma_range = c.sigma_range;
    o.sigma_bearing = c.sigma_bearing;
    slam::PlanarTruth truth = sim.truth();
    slam::PlanarEkfSlam f(o, &truth);
    // First estimates, computed here from the observations: a new landmark is initialised at
    // the propagated pose, before the step's update.
    std::map<int, Vec2> first;
    const auto observe = [&]() {
      const std::vector<slam::RangeBearingObservation> zs = sim.observe();
      for (const auto& z : zs)
        if (!f.hasLandmark(z.landmark)) first[z.landmark] = slam::landmarkFromRangeBearing(f.pose(), z.z);
      f.observe(zs, &truth);
    };
    observe();
    Vec3 propagated = f.pose();
    for (int k = 1; k <= c.steps; ++k) {
      const Vec3 before = f.pose();
      const Vec3 true_before = sim.truePose();
      const slam::PlanarOdometry odo = sim.advance();
      truth = sim.truth();
      f.propagate(odo.d, odo.cov, &truth);
      const Vec3 after = f.pose();
      CHECK_MATRIX_NEAR(after, slam::odometryMotion(before, odo.d), 1e-15);
      Eigen::Vector2d expected_column;
      switch (lin) {
        case Linearisation::Standard: {
          const auto fx = [&](const Vec3& xx) { return slam::odometryMotion(xx, odo.d); };
          const Eigen::MatrixXd N = slam::numericJacobian(fx, before);
          CHECK_MATRIX_NEAR(f.lastPropagationJacobian(), N, 1e-8);
          expected_column = slam::perpMatrix() * (after.head<2>() - before.head<2>());
          break;
        }
        case Linearisation::Ideal:
          expected_column = slam::perpMatrix() * (sim.truePose().head<2>() - true_before.head<2>());
          break;
        default:  // FEJ and OC: the propagated estimates of this and the previous step
          expected_column = slam::perpMatrix() * (after.head<2>() - propagated.head<2>());
          break;
      }
      const Eigen::Vector2d column = f.lastPropagationJacobian().block<2, 1>(0, 2);
      CHECK_MATRIX_NEAR(column, expected_column, 1e-14);
      propagated = after;
      observe();
      for (const slam::PlanarMeasurementJacobian& m : f.lastMeasurementJacobians()) {
        Mat23 H_R;
        Mat2 H_L;
        Eigen::Matrix<double, 2, 5> H;
        H << m.H_R, m.H_L;
        if (lin == Linearisation::FirstEstimates) {
          slam::rangeBearing(propagated, first[m.landmark], &H_R, &H_L);
          CHECK_MATRIX_NEAR(m.H_R, H_R, 1e-14);
          CHECK_MATRIX_NEAR(m.H_L, H_L, 1e-14);
        }
        if (lin == Linearisation::Ideal) {
          slam::rangeBearing(sim.truePose(), sim.landmarks()[static_cast<std::size_t>(m.landmark)], &H_R, &H_L);
          CHECK_MATRIX_NEAR(m.H_R, H_R, 1e-14);
        }
        const Eigen::Matrix<double, 2, 3> HN = H * nullBasis(propagated.head<2>(), first[m.landmark]);
        if (lin == Linearisation::FirstEstimates || lin == Linearisation::ObservabilityConstrained) {
          // The observability constraint H N = 0 (Huang et al. 2010, section 5).
          CHECK(HN.norm() <= 1e-12 * (1.0 + H.norm()));
        }
      }
    }
  }
}

TEST_CASE("the ideal EKF refuses to run without the truth", "[planar][unit]") {
  slam::PlanarEkfOptions o;
  o.linearisation = Linearisation::Ideal;
  CHECK_THROWS_AS(slam::PlanarEkfSlam(o), std::invalid_argument);
  const slam::PlanarTruth truth;
  slam::PlanarEkfSlam f(o, &truth);
  CHECK_THROWS_WITH(f.propagate(Vec3(0.1, 0, 0), Mat3::Identity() * 1e-4), Catch::Contains("true pose"));
  CHECK_THROWS_WITH(f.observe({{3, Vec2(1.0, 0.0)}}, &truth), Catch::Contains("landmark 3"));
  o.sigma_bearing = 0.0;
  CHECK_THROWS_WITH(slam::PlanarEkfSlam(o, &truth), Catch::Contains("sigma_bearing"));
  slam::HuangCircleConfig c;
  c.landmark_spread = 0.5;
  CHECK_THROWS_WITH(slam::validate(c), Catch::Contains("landmark_spread"));
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 0;
  CHECK_THROWS_WITH(slam::runHuangMonteCarlo(slam::HuangCircleConfig{}, Linearisation::Standard, mc),
                    Catch::Contains("runs"));
}

TEST_CASE("the standard EKF's linearised system has 2 unobservable directions, ideal/FEJ/OC have 3",
          "[planar][unit]") {
  // One run (seed 1, run 0); the window is steps 300-560 (a little over a loop, so that every
  // landmark is observed in it), after every landmark is mapped.
  slam::HuangCircleConfig c;
  const int k0 = 300, k1 = 560;
  for (Linearisation lin : kAll) {
    slam::HuangCircleRun sim(c, 1, 0);
    slam::PlanarEkfOptions o;
    o.linearisation = lin;
    o.sigma_range = c.sigma_range;
    o.sigma_bearing = c.sigma_bearing;
    slam::PlanarTruth truth = sim.truth();
    slam::PlanarEkfSlam f(o, &truth);
    f.observe(sim.observe(), &truth);
    std::unique_ptr<slam::PlanarObservabilityWindow> window;
    for (int k = 1; k <= k1; ++k) {
      const slam::PlanarOdometry odo = sim.advance();
      truth = sim.truth();
      f.propagate(odo.d, odo.cov, &truth);
      if (window) window->addPropagation(f.lastPropagationJacobian());
      f.observe(sim.observe(), &truth);
      if (k == k0) window = std::make_unique<slam::PlanarObservabilityWindow>(f.landmarkIds());
      if (window) window->addMeasurements(f.lastMeasurementJacobians());
    }
    REQUIRE(f.landmarkIds().size() == 20u);
    const slam::PlanarObservabilityReport r = window->report();
    const Eigen::VectorXd& s = r.singular_values;
    const int n = r.columns;
    INFO(slam::linearisationName(lin) << ": smallest singular values / largest: " << s(n - 4) / s(0) << " "
                                      << s(n - 3) / s(0) << " " << s(n - 2) / s(0) << " " << s(n - 1) / s(0));
    CHECK(r.columns == 43);
    CHECK(r.unobservable_directions == (lin == Linearisation::Standard ? 2 : 3));
  }
}

TEST_CASE("Huang's circles, 20 runs x 500 steps: the standard EKF is optimistic, ideal/FEJ/OC are not",
          "[planar][statistical]") {
  // Seed 3 (measured: ideal in band 0.986, standard above band 0.717 with mean ANEES 4.96,
  // FEJ 0.964 and OC 0.966 in band; docs/planar-slam.md, section 6).
  slam::HuangCircleConfig c;
  c.steps = 500;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 20;
  mc.seed = 3;
  const auto ideal = slam::runHuangMonteCarlo(c, Linearisation::Ideal, mc);
  const auto standard = slam::runHuangMonteCarlo(c, Linearisation::Standard, mc);
  const auto fej = slam::runHuangMonteCarlo(c, Linearisation::FirstEstimates, mc);
  const auto oc = slam::runHuangMonteCarlo(c, Linearisation::ObservabilityConstrained, mc);
  INFO("in band: ideal " << ideal.fraction_in_band << " standard " << standard.fraction_in_band << " fej "
                         << fej.fraction_in_band << " oc " << oc.fraction_in_band << "; mean ANEES "
                         << ideal.mean_anees << " " << standard.mean_anees << " " << fej.mean_anees << " "
                         << oc.mean_anees);
  // The first step after a known start has a rank-2 covariance (velocity noise); every later
  // step is scored.
  CHECK(ideal.defined_steps >= 499);
  CHECK(ideal.fraction_in_band >= 0.9);
  CHECK(standard.fraction_above >= 0.4);
  CHECK(standard.mean_anees > 1.3 * ideal.mean_anees);
  CHECK(fej.fraction_in_band >= 0.85);
  CHECK(oc.fraction_in_band >= 0.85);
  CHECK(standard.mean_rmse_position > ideal.mean_rmse_position);

  // The landmarks, on the same runs. landmark_anees at a step is the mean over runs and over
  // the landmarks in the map of the 2-dof landmark NEES. Each value has expectation 2 for a
  // consistent filter, but the landmarks of one run share the robot's errors, so they are not
  // independent draws: the band used is that of N = 20 independent values (chi2_2N / N, 95%
  // two-sided: [1.22, 2.97]), which holds even if a run's landmarks were one value.
  // Measured: ideal, FEJ and OC in band at all 501 steps; the standard EKF above it at 71%.
  const double lo = slam::chiSquareQuantile(0.025, 2 * mc.runs) / mc.runs;
  const double hi = slam::chiSquareQuantile(0.975, 2 * mc.runs) / mc.runs;
  struct Shares {
    int steps = 0;
    double inside = 0.0, above = 0.0;
  };
  auto shares = [&](const slam::PlanarMonteCarloResult& r) {
    Shares out;
    int in = 0, up = 0;
    for (double v : r.landmark_anees) {
      if (!std::isfinite(v)) continue;
      ++out.steps;
      in += (v >= lo && v <= hi) ? 1 : 0;
      up += v > hi ? 1 : 0;
    }
    if (out.steps) out.inside = static_cast<double>(in) / out.steps, out.above = static_cast<double>(up) / out.steps;
    return out;
  };
  const Shares li = shares(ideal), ls = shares(standard), lf = shares(fej), lo_ = shares(oc);
  INFO("landmark band [" << lo << ", " << hi << "], " << li.steps << " steps; in band / above: ideal " << li.inside
                         << " / " << li.above << ", standard " << ls.inside << " / " << ls.above << ", fej "
                         << lf.inside << " / " << lf.above << ", oc " << lo_.inside << " / " << lo_.above);
  CHECK(li.steps >= 499);
  CHECK(li.inside >= 0.95);
  CHECK(lf.inside >= 0.95);
  CHECK(lo_.inside >= 0.95);
  CHECK(ls.above > 0.3);
}

TEST_CASE("Huang's circles, 50 runs x 2500 steps, seeds 1 and 3: ANEES in band", "[planar][statistical][slow]") {
  // Measured (docs/planar-slam.md, section 6), fraction of steps in the band [2.36, 3.72]:
  //   seed 1: ideal 0.982, standard 0.047 (above 0.953), FEJ 0.978, OC 0.982
  //   seed 3: ideal 0.971, standard 0.087 (above 0.913), FEJ 0.944, OC 0.949
  slam::HuangCircleConfig c;
  for (std::uint64_t seed : {1u, 3u}) {
    slam::PlanarMonteCarloOptions mc;
    mc.runs = 50;
    mc.seed = seed;
    const auto ideal = slam::runHuangMonteCarlo(c, Linearisation::Ideal, mc);
    const auto standard = slam::runHuangMonteCarlo(c, Linearisation::Standard, mc);
    const auto fej = slam::runHuangMonteCarlo(c, Linearisation::FirstEstimates, mc);
    const auto oc = slam::runHuangMonteCarlo(c, Linearisation::ObservabilityConstrained, mc);
    INFO("seed " << seed << " in band: ideal " << ideal.fraction_in_band << " standard "
                 << standard.fraction_in_band << " fej " << fej.fraction_in_band << " oc " << oc.fraction_in_band);
    CHECK(ideal.fraction_in_band >= 0.9);
    CHECK(standard.fraction_above >= 0.7);
    CHECK(standard.mean_anees > 1.4 * ideal.mean_anees);
    CHECK(fej.fraction_in_band >= 0.9);
    CHECK(oc.fraction_in_band >= 0.9);
  }
}
