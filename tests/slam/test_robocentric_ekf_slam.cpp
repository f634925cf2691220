// The robocentric EKF-SLAM (slam/planar/robocentric_ekf_slam): its propagation against the
// numeric Jacobians of the whole state map, the world-frame pose and landmarks it reports,
// and its accuracy on Huang's circles against the standard EKF (fixed seed).
#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "slam/planar/pose_composition.hpp"
#include "slam/planar/range_bearing.hpp"
#include "slam/planar/robocentric_ekf_slam.hpp"
#include "tests/slam/matrix_match.hpp"

using slam::Mat3;
using slam::Vec2;
using slam::Vec3;

namespace {

// The robocentric motion of the whole state [x_W^R, p_1, p_2] by the increment d.
Eigen::VectorXd moveState(const Eigen::VectorXd& x, const Vec3& d) {
  Eigen::VectorXd out(x.size());
  out.head<3>() = slam::composePoses(slam::invertPose(d), x.head<3>());
  for (int i = 3; i < x.size(); i += 2) out.segment<2>(i) = slam::pointToNextFrame(d, x.segment<2>(i));
  return out;
}

struct WrapFirstHeading {
  Eigen::VectorXd operator()(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
    Eigen::VectorXd r = a - b;
    r(2) = slam::wrapAngle(r(2));
    return r;
  }
};

}  // namespace

TEST_CASE("robocentric propagation equals F P F^T + G Q G^T of the state map's numeric Jacobians",
          "[planar][jacobian]") {
  slam::PlanarEkfOptions o;
  o.initial_pose = Vec3(1.0, 2.0, 3.0);
  o.initial_covariance << 0.04, 0.01, 0.002, 0.01, 0.03, -0.001, 0.002, -0.001, 0.01;
  o.sigma_range = 0.1;
  o.sigma_bearing = 0.05;
  slam::RobocentricEkfSlam f(o);
  const Vec2 z0(2.0, 0.3), z1(3.5, -2.9);
  f.observe({{0, z0}, {1, z1}});
  // Before any motion the world-frame estimates are the initial pose and the inverse model.
  CHECK_MATRIX_NEAR(f.pose(), o.initial_pose, 1e-14);
  CHECK_MATRIX_NEAR(f.poseCovariance(), o.initial_covariance, 1e-14);
  CHECK_MATRIX_NEAR(f.landmark(1), slam::landmarkFromRangeBearing(o.initial_pose, z1), 1e-12);
  const Eigen::VectorXd x = f.state().x();
  const Eigen::MatrixXd P = f.state().P();
  const Vec3 d(0.2, 0.01, 3.1);  // a turn across pi
  Mat3 Q = Mat3::Zero();
  Q.diagonal() << 1e-4, 2e-5, 3e-4;
  f.propagate(d, Q);
  const Eigen::MatrixXd Fx = slam::numericJacobian([&](const Eigen::VectorXd& s) { return moveState(s, d); }, x,
                                                   static_cast<int>(x.size()), slam::EuclideanPlus{}, WrapFirstHeading{});
  const Eigen::MatrixXd Fd = slam::numericJacobian([&](const Vec3& dd) { return moveState(x, dd); }, d, 3,
                                                   slam::EuclideanPlus{}, WrapFirstHeading{});
  CHECK_MATRIX_NEAR(f.state().x(), moveState(x, d), 1e-14);
  const Eigen::MatrixXd expected = Fx * P * Fx.transpose() + Fd * Q * Fd.transpose();
  CHECK_MATRIX_NEAR(f.state().P(), expected, 1e-9);
  // The world-frame pose is (-) x_W^R with covariance J P_WW J^T.
  const Eigen::MatrixXd J = slam::numericJacobian([](const Vec3& w) { return slam::invertPose(w); },
                                                  Vec3(f.state().x().head<3>()), 3, slam::EuclideanPlus{},
                                                  WrapFirstHeading{});
  const Eigen::MatrixXd P_pose = J * f.state().P().topLeftCorner<3, 3>() * J.transpose();
  CHECK_MATRIX_NEAR(f.poseCovariance(), P_pose, 1e-9);
  // The transitions recorded for the observability analysis are the blocks of the numeric Fx.
  CHECK_MATRIX_NEAR(f.lastWorldTransition(), Fx.topLeftCorner(3, 3), 1e-7);
  for (int i = 0; i < 2; ++i) CHECK_MATRIX_NEAR(f.lastLandmarkTransition(), Fx.block(3 + 2 * i, 3 + 2 * i, 2, 2), 1e-7);
  // So are the recorded measurement Jacobians: H_L of the landmark at its estimate, nothing on x_W^R.
  const Eigen::VectorXd x1 = f.state().x();
  f.observe({{1, Vec2(3.4, -2.8)}});
  REQUIRE(f.lastMeasurementJacobians().size() == 1u);
  const slam::PlanarMeasurementJacobian& m = f.lastMeasurementJacobians()[0];
  CHECK(m.landmark == 1);
  CHECK(m.H_R.isZero(0.0));
  const Eigen::MatrixXd H = slam::numericJacobian([](const Vec2& p) { return slam::rangeBearing(Vec3::Zero(), p); },
                                                  Vec2(x1.segment<2>(5)));
  CHECK_MATRIX_NEAR(m.H_L, H, 1e-7);
}

TEST_CASE("Huang's circles, 20 runs x 500 steps: the robocentric EKF is more accurate than the standard EKF",
          "[planar][statistical]") {
  // Seed 3, measured: position RMSE 0.240 m vs 0.302 m, heading 1.62 vs 1.98 deg; its mean
  // ANEES 3.93 (standard 4.96) but it is not consistent either (docs/planar-slam.md, 6).
  slam::HuangCircleConfig c;
  c.steps = 500;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = 20;
  mc.seed = 3;
  const auto robo = slam::runHuangMonteCarloRobocentric(c, mc);
  const auto standard = slam::runHuangMonteCarlo(c, slam::Linearisation::Standard, mc);
  INFO("RMSE position " << robo.mean_rmse_position << " vs " << standard.mean_rmse_position << ", heading "
                        << robo.mean_rmse_heading << " vs " << standard.mean_rmse_heading);
  CHECK(robo.estimator == "robocentric_ekf");
  CHECK(robo.defined_steps >= 499);
  CHECK(robo.mean_rmse_position < 0.9 * standard.mean_rmse_position);
  CHECK(robo.mean_rmse_heading < 0.9 * standard.mean_rmse_heading);
}
