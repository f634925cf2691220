// Data association for planar EKF-SLAM (slam/planar/data_association): the joint covariance of
// the predicted measurements against central differences, individual and joint compatibility
// against their closed forms, and nearest neighbour against JCBB where they must differ.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/planar/data_association.hpp"
#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/planar/range_bearing.hpp"
#include "slam/util/chi_square.hpp"
#include "tests/slam/matrix_match.hpp"

using slam::AssociationMethod;
using slam::AssociationOptions;
using slam::AssociationResult;
using slam::Mat2;
using slam::Mat3;
using slam::Vec2;
using slam::Vec3;

namespace {

AssociationOptions options(AssociationMethod m) {
  AssociationOptions o;
  o.method = m;
  return o;
}

// Two landmarks 0.1 rad apart at 5 m whose predictions share a heading uncertainty of 0.1 rad
// (the robot's), with 0.01 rad and 0.05 m of their own; R = diag(0.05^2, 0.01^2).
struct SharedHeading {
  std::vector<Vec2> z_hat{Vec2(5.0, 0.0), Vec2(5.0, 0.1)};
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(4, 4);
  Mat2 R = Vec2(0.05 * 0.05, 0.01 * 0.01).asDiagonal();
  SharedHeading() {
    const double sh = 0.1 * 0.1, own = 0.01 * 0.01, range = 0.05 * 0.05;
    C(0, 0) = C(2, 2) = range;
    C(1, 1) = C(3, 3) = sh + own;
    C(1, 3) = C(3, 1) = sh;  // both bearings move with the robot's heading
  }
};

}  // namespace

TEST_CASE("predictAll: the predicted measurements and C = H P H^T against central differences", "[planar][association]") {
  slam::PlanarEkfOptions o;
  o.initial_pose = Vec3(1.0, -0.5, 0.3);
  o.initial_covariance << 0.04, 0.01, 0.002, 0.01, 0.03, -0.001, 0.002, -0.001, 0.01;
  o.sigma_range = 0.1;
  o.sigma_bearing = 0.02;
  slam::PlanarEkfSlam f(o);
  const std::vector<Vec2> lm = {Vec2(4.0, 1.0), Vec2(2.0, 3.5), Vec2(-1.0, 2.0), Vec2(3.0, -2.0)};
  std::vector<slam::RangeBearingObservation> zs;
  for (int i = 0; i < 4; ++i) zs.push_back({10 + i, slam::rangeBearing(f.pose(), lm[static_cast<std::size_t>(i)])});
  f.observe(zs);
  Mat3 Q = Mat3::Identity() * 1e-3;
  f.propagate(Vec3(0.5, 0.1, 0.05), Q);
  f.observe(zs);  // correlations between the robot and every landmark

  std::vector<Vec2> z_hat;
  Eigen::MatrixXd C;
  f.predictAll(&z_hat, &C);
  REQUIRE(z_hat.size() == 4);
  REQUIRE(C.rows() == 8);
  // The stacked prediction as a function of the state vector [x_R ; l_1 ; ... ; l_4].
  Eigen::VectorXd x(11);
  x.head<3>() = f.pose();
  for (int i = 0; i < 4; ++i) x.segment<2>(3 + 2 * i) = f.landmark(f.landmarkIds()[static_cast<std::size_t>(i)]);
  CHECK_MATRIX_NEAR(x, f.state().x(), 0.0);  // the state's layout is that vector
  const auto g = [](const Eigen::VectorXd& xx) {
    Eigen::VectorXd out(8);
    for (int i = 0; i < 4; ++i) out.segment<2>(2 * i) = slam::rangeBearing(xx.head<3>(), xx.segment<2>(3 + 2 * i));
    return out;
  };
  const Eigen::VectorXd gx = g(x);
  for (int i = 0; i < 4; ++i) CHECK_MATRIX_NEAR(z_hat[static_cast<std::size_t>(i)], Vec2(gx.segment<2>(2 * i)), 1e-15);
  const Eigen::MatrixXd J = slam::numericJacobian(g, x);
  const Eigen::MatrixXd C_num = J * f.state().P() * J.transpose();
  CHECK_MATRIX_NEAR(C, C_num, 1e-9);
  CHECK_MATRIX_NEAR(f.measurementNoise(), Mat2(Vec2(0.01, 0.0004).asDiagonal()), 1e-17);
}

TEST_CASE("jointMahalanobis: one pairing is the individual distance, two the stacked closed form", "[planar][association]") {
  const SharedHeading s;
  const std::vector<Vec2> z = {Vec2(5.1, 0.05), Vec2(4.9, 0.16)};
  const Vec2 nu0 = slam::rangeBearingInnovation(z[0], s.z_hat[0]);
  const Mat2 S0 = s.C.block<2, 2>(0, 0) + s.R;
  CHECK(slam::jointMahalanobis(z, s.R, s.z_hat, s.C, {0, -1}) == Approx(nu0.dot(S0.inverse() * nu0)).epsilon(1e-12));
  Eigen::Vector4d nu;
  nu << nu0, slam::rangeBearingInnovation(z[1], s.z_hat[1]);
  Eigen::Matrix4d S = s.C;
  S.topLeftCorner<2, 2>() += s.R;
  S.bottomRightCorner<2, 2>() += s.R;
  CHECK(slam::jointMahalanobis(z, s.R, s.z_hat, s.C, {0, 1}) == Approx(nu.dot(S.inverse() * nu)).epsilon(1e-12));
  // Swapped pairing: the landmarks' blocks are taken in the pairing's order.
  Eigen::Vector4d nus;
  nus << slam::rangeBearingInnovation(z[0], s.z_hat[1]), slam::rangeBearingInnovation(z[1], s.z_hat[0]);
  Eigen::Matrix4d Ss;
  Ss << s.C.block<2, 2>(2, 2) + s.R, s.C.block<2, 2>(2, 0), s.C.block<2, 2>(0, 2), s.C.block<2, 2>(0, 0) + s.R;
  CHECK(slam::jointMahalanobis(z, s.R, s.z_hat, s.C, {1, 0}) == Approx(nus.dot(Ss.inverse() * nus)).epsilon(1e-12));
  CHECK(slam::jointMahalanobis(z, s.R, s.z_hat, s.C, {-1, -1}) == 0.0);
  // The bearing is compared wrapped: a return at -pi + 0.01 against a prediction at pi - 0.01.
  const std::vector<Vec2> zw = {Vec2(5.0, -M_PI + 0.01)};
  const std::vector<Vec2> hw = {Vec2(5.0, M_PI - 0.01)};
  const Eigen::MatrixXd Cw = Eigen::MatrixXd::Identity(2, 2) * 1e-4;
  const Mat2 Rw = Mat2::Identity() * 1e-4;
  CHECK(slam::jointMahalanobis(zw, Rw, hw, Cw, {0}) == Approx(0.02 * 0.02 / 2e-4).epsilon(1e-9));
}

TEST_CASE("a common heading error: nearest neighbour swaps two landmarks, JCBB pairs them right", "[planar][association]") {
  // The robot's heading is off by 0.08 rad: both returns are shifted by it. Individually the
  // return of landmark 0 (bearing 0.08) is nearer landmark 1 (0.1) and the nearest-neighbour
  // gate, greedy over the smallest distances, pairs it there and the other return with
  // landmark 0 (0.18 from it, inside the 0.99 gate of the shared heading sd 0.1). The swapped
  // pairs disagree by 0.2 rad about the heading error, 14 times their own 0.014 rad, so JCBB
  // rejects them jointly and keeps the pairing whose innovations agree.
  const SharedHeading s;
  const std::vector<Vec2> z = {Vec2(5.0, 0.08), Vec2(5.0, 0.18)};
  const AssociationResult nn = slam::associate(z, s.R, s.z_hat, s.C, options(AssociationMethod::NearestNeighbour));
  CHECK(nn.landmark == std::vector<int>{1, 0});
  CHECK(nn.pairs == 2);
  const AssociationResult jc = slam::associate(z, s.R, s.z_hat, s.C, options(AssociationMethod::Jcbb));
  CHECK(jc.landmark == std::vector<int>{0, 1});
  CHECK(jc.pairs == 2);
  CHECK(jc.nodes > 0);
  CHECK_FALSE(jc.node_limit);
  CHECK(jc.joint_d2 == Approx(slam::jointMahalanobis(z, s.R, s.z_hat, s.C, {0, 1})).epsilon(1e-12));
  CHECK(jc.joint_d2 <= slam::chiSquareQuantile(0.99, 4));
  CHECK(slam::jointMahalanobis(z, s.R, s.z_hat, s.C, {1, 0}) > slam::chiSquareQuantile(0.99, 4));
}

TEST_CASE("association: clutter far from every landmark is new, a compatible leftover is dropped, order is free",
          "[planar][association]") {
  // Five landmarks well apart, independent predictions; the returns permuted, with one far
  // return (new) and one between two landmarks that are both taken (dropped).
  std::vector<Vec2> z_hat;
  for (int i = 0; i < 5; ++i) z_hat.emplace_back(3.0 + i, -1.0 + 0.5 * i);
  const Eigen::MatrixXd C = Eigen::MatrixXd::Identity(10, 10) * 1e-3;
  const Mat2 R = Mat2::Identity() * 1e-3;
  std::vector<Vec2> z = {z_hat[3] + Vec2(0.02, -0.01), z_hat[0] + Vec2(-0.03, 0.02), Vec2(20.0, 2.5),
                         z_hat[4] + Vec2(0.01, 0.01), z_hat[1] + Vec2(0.0, -0.02), z_hat[2] + Vec2(0.01, 0.0),
                         z_hat[2] + Vec2(-0.05, 0.05)};
  for (AssociationMethod m : {AssociationMethod::NearestNeighbour, AssociationMethod::Jcbb}) {
    INFO(slam::associationMethodName(m));
    const AssociationResult r = slam::associate(z, R, z_hat, C, options(m));
    CHECK(r.landmark == std::vector<int>{3, 0, AssociationResult::kNew, 4, 1, 2, AssociationResult::kDropped});
    CHECK(r.pairs == 5);
  }
  // Nothing to pair with: every return is new; no return: nothing.
  const AssociationResult empty = slam::associate(z, R, {}, Eigen::MatrixXd(0, 0), options(AssociationMethod::Jcbb));
  CHECK(empty.landmark == std::vector<int>(z.size(), AssociationResult::kNew));
  CHECK(slam::associate({}, R, z_hat, C, options(AssociationMethod::Jcbb)).landmark.empty());
}

TEST_CASE("JCBB: the node limit stops the search with the best hypothesis so far", "[planar][association]") {
  // Ten landmarks in a row, 0.02 rad apart, all predictions sharing a 0.2 rad heading sd: every
  // return is individually compatible with every landmark (10! pairings). The returns are
  // shifted by a common 0.005 rad, so nearest-first descent finds the right pairing in its
  // first 11 nodes (10 levels and the leaf).
  std::vector<Vec2> z_hat, z;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(20, 20);
  for (int i = 0; i < 10; ++i) {
    z_hat.emplace_back(5.0, 0.02 * i);
    z.emplace_back(5.0, 0.02 * i + 0.005);
    C(2 * i, 2 * i) = 1e-4;
    for (int j = 0; j < 10; ++j) C(2 * i + 1, 2 * j + 1) = 0.04;
    C(2 * i + 1, 2 * i + 1) += 1e-6;
  }
  const Mat2 R = Vec2(1e-4, 1e-6).asDiagonal();
  AssociationOptions o = options(AssociationMethod::Jcbb);
  o.max_nodes = 5;
  const AssociationResult r = slam::associate(z, R, z_hat, C, o);
  CHECK(r.node_limit);
  CHECK(r.nodes == 6);
  // No leaf reached: the best so far is the empty hypothesis, and every return, compatible
  // with some landmark, is dropped rather than made a new landmark.
  CHECK(r.pairs == 0);
  CHECK(r.landmark == std::vector<int>(10, AssociationResult::kDropped));
  o.max_nodes = 200000;
  const AssociationResult full = slam::associate(z, R, z_hat, C, o);
  CHECK_FALSE(full.node_limit);
  CHECK(full.nodes >= 11);
  for (int k = 0; k < 10; ++k) CHECK(full.landmark[static_cast<std::size_t>(k)] == k);
  // Nearest neighbour agrees here (each return's nearest landmark is its own).
  const AssociationResult nn = slam::associate(z, R, z_hat, C, options(AssociationMethod::NearestNeighbour));
  CHECK(nn.landmark == full.landmark);
  CHECK(nn.nodes == 0);
}

TEST_CASE("association: bad input is refused with the field named", "[planar][association]") {
  const SharedHeading s;
  const std::vector<Vec2> z = {Vec2(5.0, 0.0)};
  CHECK_THROWS_WITH(slam::associate(z, s.R, s.z_hat, s.C, options(AssociationMethod::Known)),
                    Catch::Contains("known"));
  CHECK_THROWS_WITH(slam::associate(z, s.R, s.z_hat, Eigen::MatrixXd::Zero(3, 3), options(AssociationMethod::Jcbb)),
                    Catch::Contains("C is 3 x 3"));
  AssociationOptions o = options(AssociationMethod::Jcbb);
  o.gate_probability = 1.0;
  CHECK_THROWS_WITH(slam::associate(z, s.R, s.z_hat, s.C, o), Catch::Contains("gate_probability"));
  o = options(AssociationMethod::Jcbb);
  o.max_nodes = 0;
  CHECK_THROWS_WITH(slam::associate(z, s.R, s.z_hat, s.C, o), Catch::Contains("max_nodes"));
  CHECK_THROWS_WITH(slam::associate({Vec2(NAN, 0.0)}, s.R, s.z_hat, s.C, options(AssociationMethod::Jcbb)),
                    Catch::Contains("not finite"));
}
