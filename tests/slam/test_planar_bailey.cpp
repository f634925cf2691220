// Bailey's configuration (slam/planar/bicycle_motion, bailey_loop): the bicycle increment's
// Jacobians against central differences at hard points, the waypoint-steering truth and its
// sensor, and the EKFs' consistency on the loop (fixed seeds; docs/planar-slam.md, section 11).
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/bicycle_motion.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "slam/planar/range_bearing.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/planar_test_util.hpp"

using slam::Mat3;
using slam::Mat32;
using slam::Vec2;
using slam::Vec3;

namespace {

using slam_test::WrapMinus;

const double kDeg = M_PI / 180.0;

}  // namespace

TEST_CASE("bicycleIncrement Jacobian matches central differences and moves along the steered direction",
          "[planar][jacobian]") {
  const double dt = 0.025, B = 4.0;
  // Steer 0, tiny, at the limits, beyond them (the model itself has none), near +-90 deg.
  for (double g : {0.0, 1e-9, 30.0 * kDeg, -30.0 * kDeg, 1.2, -M_PI / 2 + 1e-6, 3.0})
    for (double v : {3.0, 0.0, -1.5}) {
      INFO("v " << v << " gamma " << g);
      Mat32 J;
      const Vec3 d = slam::bicycleIncrement(v, g, dt, B, &J);
      const auto f = [&](const Eigen::Vector2d& u) { return slam::bicycleIncrement(u(0), u(1), dt, B); };
      CHECK_MATRIX_NEAR(J, slam::numericJacobian(f, Eigen::Vector2d(v, g)), 1e-9);
      // Through the odometry model: p' = p + v dt [cos(phi + g), sin(phi + g)], phi' = phi + v dt sin(g) / B.
      for (double phi : {0.0, M_PI, -M_PI, M_PI - 1e-9, -2.0}) {
        const Vec3 x(5.0, -3.0, phi);
        const Vec3 out = slam::odometryMotion(x, d);
        CHECK(out(0) == Approx(5.0 + v * dt * std::cos(phi + g)).margin(1e-14));
        CHECK(out(1) == Approx(-3.0 + v * dt * std::sin(phi + g)).margin(1e-14));
        CHECK(std::abs(slam::wrapAngle(out(2) - phi - v * dt * std::sin(g) / B)) < 1e-14);
      }
    }
}

TEST_CASE("the bicycle step's Jacobians w.r.t. pose and controls match central differences", "[planar][jacobian]") {
  // The filter's propagation x' = odometryMotion(x, bicycleIncrement(u)): Phi = J_out_x and
  // G_u = J_out_d J_d_u, differentiated at once, with headings at 0 and across +-pi.
  const double dt = 0.025, B = 4.0;
  for (double phi : {0.0, 1e-7, M_PI, -M_PI, M_PI - 1e-9, 1.0})
    for (double g : {0.0, 0.4, -30.0 * kDeg}) {
      const Vec3 x(-2.0, 7.0, phi);
      const Eigen::Vector2d u(3.0, g);
      Mat32 J_d_u;
      Mat3 J_out_x, J_out_d;
      const Vec3 d = slam::bicycleIncrement(u(0), u(1), dt, B, &J_d_u);
      slam::odometryMotion(x, d, &J_out_x, &J_out_d);
      const auto f_x = [&](const Vec3& xx) { return slam::odometryMotion(xx, d); };
      const auto f_u = [&](const Eigen::Vector2d& uu) {
        return slam::odometryMotion(x, slam::bicycleIncrement(uu(0), uu(1), dt, B));
      };
      INFO("phi " << phi << " gamma " << g);
      CHECK_MATRIX_NEAR(J_out_x, slam::numericJacobian(f_x, x, 3, slam::EuclideanPlus{}, WrapMinus{2}), 1e-8);
      const Eigen::MatrixXd G = J_out_d * J_d_u;
      CHECK_MATRIX_NEAR(G, slam::numericJacobian(f_u, u, 2, slam::EuclideanPlus{}, WrapMinus{2}), 1e-8);
    }
}

TEST_CASE("Bailey's loop: the truth steers through every waypoint within the steer and rate limits",
          "[planar][unit]") {
  slam::BaileyLoopConfig c;
  slam::BaileyLoopRun a(c, 1, 0), b(c, 1, 7);
  REQUIRE(a.steps() == b.steps());
  const std::vector<Vec2> wp = slam::baileyExampleWaypoints();
  REQUIRE(wp.size() == 17);
  REQUIRE(a.landmarks().size() == 35);
  // About one loop of 635 m at 3 m/s (plus the 43 m to the first waypoint): 200-260 s.
  CHECK(a.steps() * c.dt > 200.0);
  CHECK(a.steps() * c.dt < 260.0);
  std::size_t next = 0;
  double prev_steer = 0.0;
  int observations = 0;
  while (a.step() < a.steps()) {
    const Vec2 u = a.command(a.step());
    CHECK(u(0) == c.speed);
    CHECK(std::abs(u(1)) <= c.max_steer + 1e-15);
    CHECK(std::abs(u(1) - prev_steer) <= c.max_steer_rate * c.dt + 1e-15);
    prev_steer = u(1);
    a.advance();
    b.advance();
    REQUIRE(a.truePose() == b.truePose());  // the truth has no noise
    if (next < wp.size() && (a.truePose().head<2>() - wp[next]).norm() < c.at_waypoint) ++next;
    if (a.observationDue()) {
      ++observations;
      for (const auto& o : a.observe()) {
        const Vec2 z = slam::rangeBearing(a.truePose(), a.landmarks()[static_cast<std::size_t>(o.landmark)]);
        CHECK(z(0) < c.max_range);
        CHECK(std::abs(z(1)) < M_PI / 2);  // the frontal half-disc
        CHECK(std::abs(o.z(0) - z(0)) < 6.0 * c.sigma_range);
      }
    }
  }
  CHECK(next == wp.size());
  CHECK(observations == a.steps() / c.observe_every);
  CHECK_THROWS_AS(a.advance(), std::logic_error);
}

TEST_CASE("Bailey's loop refuses bad configurations, naming the field", "[planar][unit]") {
  const auto fails = [](auto edit, const char* field) {
    slam::BaileyLoopConfig c;
    edit(c);
    try {
      slam::BaileyLoopRun run(c, 1, 0);
      FAIL("no exception for " << field);
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains(field));
    }
  };
  fails([](slam::BaileyLoopConfig& c) { c.wheelbase = 0.0; }, "wheelbase");
  fails([](slam::BaileyLoopConfig& c) { c.max_steer = 2.0; }, "max_steer");
  fails([](slam::BaileyLoopConfig& c) { c.observe_every = 0; }, "observe_every");
  fails([](slam::BaileyLoopConfig& c) { c.sigma_bearing = -1.0; }, "sigma_bearing");
  fails([](slam::BaileyLoopConfig& c) { c.loops = 0; }, "loops");
  fails([](slam::BaileyLoopConfig& c) { c.waypoints = {Vec2(1.0, 0.0)}; }, "waypoints");
  // A waypoint inside the turning circle beside the start cannot be reached within 1 m.
  fails([](slam::BaileyLoopConfig& c) { c.waypoints = {Vec2(0.0, 7.0), Vec2(0.1, 7.0)}; c.at_waypoint = 0.01; },
        "waypoints");
}

TEST_CASE("Bailey's loop, 10 runs: the standard EKF becomes optimistic, the ideal EKF does not",
          "[planar][statistical]") {
  // Seed 1, 10 runs of one loop (1097 scored observation steps, band [1.679, 4.698]); measured:
  // ideal in band 0.995 (mean ANEES 3.21), standard above the band 0.467 (mean 4.43).
  slam::BaileyLoopConfig c;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 10;
  mc.seed = 1;
  const auto ideal = slam::runBaileyMonteCarlo(c, slam::Linearisation::Ideal, mc);
  const auto standard = slam::runBaileyMonteCarlo(c, slam::Linearisation::Standard, mc);
  INFO("ideal in band " << ideal.fraction_in_band << " mean " << ideal.mean_anees << "; standard above "
                        << standard.fraction_above << " mean " << standard.mean_anees);
  CHECK(ideal.defined_steps == static_cast<int>(ideal.anees.size()) - 1);
  CHECK(ideal.fraction_in_band >= 0.9);
  CHECK(standard.fraction_above >= 0.3);
  CHECK(standard.mean_anees > 1.2 * ideal.mean_anees);
}

TEST_CASE("Bailey's loop, 50 runs, seeds 1 and 2: the ideal EKF in band, the standard EKF out once the heading "
          "error exceeds 2.5 degrees",
          "[planar][statistical][slow]") {
  // Measured (docs/planar-slam.md, section 13), band [2.360, 3.716], 1097 steps:
  //   seed 1: ideal in band 0.993, standard above 0.577; seed 2: ideal 0.973, standard 0.574.
  // Steps binned by the true heading error's RMS over the runs: the standard EKF is in band in
  // >= 0.93 of the steps below 2 degrees and above it in >= 0.99 of the steps from 2.5 degrees.
  slam::BaileyLoopConfig c;
  const double deg = M_PI / 180.0;
  for (std::uint64_t seed : {1u, 2u}) {
    slam::PlanarMonteCarloOptions mc;
    mc.runs = 50;
    mc.seed = seed;
    const auto ideal = slam::runBaileyMonteCarlo(c, slam::Linearisation::Ideal, mc);
    const auto standard = slam::runBaileyMonteCarlo(c, slam::Linearisation::Standard, mc);
    INFO("seed " << seed << ": ideal in band " << ideal.fraction_in_band << ", standard above "
                 << standard.fraction_above);
    CHECK(ideal.fraction_in_band >= 0.9);
    CHECK(standard.fraction_above >= 0.4);
    const auto bins = slam::binAnees(standard, standard.rmse_heading, {0.0, 2.0 * deg, 2.5 * deg, 10.0 * deg});
    REQUIRE(bins.size() == 3);
    INFO("below 2 deg: " << bins[0].steps << " steps, in band " << bins[0].fraction_in_band << "; from 2.5 deg: "
                         << bins[2].steps << " steps, above " << bins[2].fraction_above);
    CHECK(bins[0].steps >= 200);
    CHECK(bins[0].fraction_in_band >= 0.9);
    CHECK(bins[2].steps >= 200);
    CHECK(bins[2].fraction_above >= 0.95);
  }
}

TEST_CASE("Bailey's loop with twice the steer and bearing noise: the ideal EKF's early excess is the bias of the "
          "noisy increment",
          "[planar][statistical][slow]") {
  // 50 runs, seed 1, sigma_steer 6 deg, sigma_bearing 2 deg (measured: raw increment, ideal in
  // band 0.913 and above the band in 0.475 of the first 200 scored steps (40 s); unbiased
  // increment: in band 0.995, none of the first 200 above).
  slam::BaileyLoopConfig c;
  c.sigma_steer *= 2.0;
  c.sigma_bearing *= 2.0;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 50;
  mc.seed = 1;
  const auto above_early = [](const slam::PlanarMonteCarloResult& r) {
    int above = 0;
    for (int k = 1; k <= 200; ++k) above += r.anees[static_cast<std::size_t>(k)] > r.band_high ? 1 : 0;
    return above / 200.0;
  };
  const auto raw = slam::runBaileyMonteCarlo(c, slam::Linearisation::Ideal, mc);
  c.unbiased_increment = true;
  const auto unbiased = slam::runBaileyMonteCarlo(c, slam::Linearisation::Ideal, mc);
  INFO("raw: in band " << raw.fraction_in_band << ", first 40 s above " << above_early(raw) << "; unbiased: in band "
                       << unbiased.fraction_in_band << ", first 40 s above " << above_early(unbiased));
  CHECK(above_early(raw) >= 0.3);
  CHECK(above_early(unbiased) <= 0.05);
  CHECK(unbiased.fraction_in_band >= 0.95);
}

TEST_CASE("FastSLAM on Bailey's loop: every observation scored, bit-identical on a rerun", "[planar][unit]") {
  // Only the harness (its consistency is documented, not asserted: with 100-1000 particles it is
  // above the band in 63-95 % of the steps, docs/planar-slam.md, section 12.4).
  slam::BaileyLoopConfig c;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 2;
  mc.seed = 1;
  slam::FastSlamOptions fo;
  fo.particles = 30;
  const auto a = slam::runBaileyMonteCarloFastSlam(c, fo, mc);
  const auto b = slam::runBaileyMonteCarloFastSlam(c, fo, mc);
  CHECK(a.estimator == "fastslam");
  REQUIRE(a.anees.size() == 1098);
  CHECK(a.defined_steps >= 1090);
  CHECK(a.time[1] == Approx(0.2));
  CHECK(a.time.back() == Approx(1097 * 0.2));
  bool same = true;
  for (std::size_t k = 0; k < a.anees.size(); ++k)
    same = same && (a.anees[k] == b.anees[k] || (std::isnan(a.anees[k]) && std::isnan(b.anees[k])));
  CHECK(same);
  CHECK(a.mean_rmse_position == b.mean_rmse_position);
}
