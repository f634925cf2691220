// Tests of slam/geometry/projective: the bilinear matrices and constructions against direct
// Euclidean computation, every Jacobian against central differences (also at points at
// infinity, the origin and axis-parallel lines), the scale invariance and rank of the
// incidence tests, and on simulated noisy data that the statistic of a true relation
// follows its chi-square distribution (N = 20000 per case, fixed seeds).
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "slam/geometry/numeric_diff.hpp"
#include "slam/geometry/projective.hpp"
#include "slam/util/rng.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/slam/projective_test_util.hpp"

using namespace slam;
using slam_test::MatrixNear;

namespace {

constexpr int kSamples = 20000;

Vec4 hom(const Vec3& p, double w = 1.0) {
  Vec4 X;
  X << w * p, w;
  return X;
}

// Plane with unit normal n through point q: [n ; -n . q].
Vec4 planeThrough(const Vec3& n, const Vec3& q) {
  Vec4 A;
  A << n, -n.dot(q);
  return A;
}

// Points (homogeneous) where the generic formulas are at their edges: ordinary, at the
// origin, at infinity, on an axis, with a negative scale.
std::vector<Vec4> testPoints() {
  return {hom(Vec3(1.0, -2.0, 3.5)), hom(Vec3::Zero()), Vec4(0.3, -0.4, 0.5, 0.0),
          Vec4(0.0, 0.0, 1.0, 0.0), hom(Vec3(0.0, 0.0, 4.0)), hom(Vec3(-0.7, 0.2, 1.1), -2.5)};
}

// Planes: ordinary, through the origin, axis-aligned, the plane at infinity.
std::vector<Vec4> testPlanes() {
  return {planeThrough(Vec3(0.3, -0.5, 0.8).normalized(), Vec3(1.0, 2.0, -1.0)),
          planeThrough(Vec3::UnitZ(), Vec3::Zero()), planeThrough(Vec3::UnitX(), Vec3(2.0, 0.0, 0.0)),
          Vec4(0.0, 0.0, 0.0, 1.0), Vec4(-1.0, 2.0, 0.5, 3.0)};
}

// Lines: ordinary, through the origin, parallel to an axis, a line at infinity.
std::vector<Vec6> testLines() {
  const Vec4 p = hom(Vec3(1.0, -2.0, 3.5));
  return {joinPoints(p, hom(Vec3(-0.5, 1.0, 2.0))), joinPoints(hom(Vec3::Zero()), hom(Vec3(1.0, 2.0, 3.0))),
          joinPoints(hom(Vec3(1.0, 1.0, 0.0)), hom(Vec3(1.0, 1.0, 5.0))),
          joinPoints(Vec4(1.0, 0.0, 0.0, 0.0), Vec4(0.0, 1.0, 0.0, 0.0)), joinPoints(p, Vec4(0.0, 0.0, 1.0, 0.0))};
}

Eigen::Matrix<double, 1, 1> scalar(double v) {
  return Eigen::Matrix<double, 1, 1>(v);
}

}  // namespace

// ---- constructions against direct computation --------------------------------------------

TEST_CASE("join of two points is the Plücker line of direction and moment", "[projective][unit]") {
  const Vec3 p(1.0, -2.0, 3.5), q(-0.5, 1.0, 2.0);
  const Vec6 L = joinPoints(hom(p), hom(q));
  CHECK_MATRIX_NEAR(L.head<3>(), q - p, 1e-15);
  CHECK_MATRIX_NEAR(L.tail<3>(), p.cross(q - p), 1e-14);
  // Bilinear and antisymmetric: the scales multiply, swapping the points flips the sign.
  CHECK_MATRIX_NEAR(joinPoints(hom(p, 2.0), hom(q, -3.0)), -6.0 * L, 1e-13);
  CHECK_MATRIX_NEAR(piMatrix(hom(p)) * hom(q), -piMatrix(hom(q)) * hom(p), 1e-14);
  // Plücker constraint, and both points lie on the line.
  CHECK(L.dot(plueckerDuality() * L) == Approx(0.0).margin(1e-13));
  CHECK_MATRIX_NEAR(pointOnLineResidual(hom(p), L), Vec4::Zero(), 1e-13);
  CHECK_MATRIX_NEAR(pointOnLineResidual(hom(q, 4.0), L), Vec4::Zero(), 1e-13);
  CHECK_MATRIX_NEAR(pointOnLineResidual(hom(p + 0.37 * (q - p)), L), Vec4::Zero(), 1e-13);
  // A point at infinity in direction v: the line through p parallel to v.
  const Vec3 v(0.0, 0.0, 1.0);
  const Vec6 Lv = joinPoints(hom(p), Vec4(0.0, 0.0, 1.0, 0.0));
  CHECK_MATRIX_NEAR(Lv.head<3>(), v, 0.0);
  CHECK_MATRIX_NEAR(Lv.tail<3>(), p.cross(v), 1e-15);
}

TEST_CASE("line meets plane at the point found by solving p + t d directly", "[projective][unit]") {
  const Vec3 p(1.0, -2.0, 3.5), q(-0.5, 1.0, 2.0);
  const Vec6 L = joinPoints(hom(p), hom(q));
  for (const Vec4& A : testPlanes()) {
    const Vec3 n = A.head<3>();
    const Vec4 X = meetLinePlane(L, A);
    CHECK(A.dot(X) == Approx(0.0).margin(1e-12));
    CHECK_MATRIX_NEAR(pointOnLineResidual(X, L), Vec4::Zero(), 1e-12);
    if (n.norm() > 0.0) {
      const Vec3 d = q - p;
      const double t = -(n.dot(p) + A(3)) / n.dot(d);
      CHECK_MATRIX_NEAR(X.head<3>() / X(3), p + t * d, 1e-12);
    } else {  // the plane at infinity: the point at infinity of the line's direction
      CHECK(X(3) == 0.0);
      CHECK(X.head<3>().cross(q - p).norm() == Approx(0.0).margin(1e-14));
    }
  }
  // A line parallel to the plane meets it at infinity, in its direction.
  const Vec4 Xinf = meetLinePlane(L, planeThrough((q - p).cross(Vec3::UnitX()).normalized(), Vec3::Zero()));
  CHECK(Xinf(3) == Approx(0.0).margin(1e-14));
  CHECK(Xinf.head<3>().normalized().cross((q - p).normalized()).norm() == Approx(0.0).margin(1e-14));
}

TEST_CASE("line of two planes lies in both and has direction n1 x n2", "[projective][unit]") {
  const Vec4 A = planeThrough(Vec3(0.3, -0.5, 0.8).normalized(), Vec3(1.0, 2.0, -1.0));
  const Vec4 B = planeThrough(Vec3(-1.0, 0.2, 0.4).normalized(), Vec3(0.0, -1.0, 3.0));
  const Vec6 L = meetPlanes(A, B);
  CHECK_MATRIX_NEAR(L.head<3>(), A.head<3>().cross(B.head<3>()), 1e-15);
  CHECK_MATRIX_NEAR(piBarMatrix(A) * B, -piBarMatrix(B) * A, 1e-14);
  CHECK_MATRIX_NEAR(piBarMatrix(A), plueckerDuality() * piMatrix(A), 0.0);
  CHECK(L.dot(plueckerDuality() * L) == Approx(0.0).margin(1e-14));
  // Two points of the line (closest to the origin, and one step along it) are on both planes.
  const Vec3 p0 = L.head<3>().cross(L.tail<3>()) / L.head<3>().squaredNorm();
  for (const Vec3& x : {p0, Vec3(p0 + 2.5 * L.head<3>())}) {
    CHECK(A.dot(hom(x)) == Approx(0.0).margin(1e-14));
    CHECK(B.dot(hom(x)) == Approx(0.0).margin(1e-14));
  }
  // The moment is x cross the direction for any point x of the line.
  CHECK_MATRIX_NEAR(L.tail<3>(), p0.cross(L.head<3>()), 1e-14);
  // Each plane contains the line: Γ(L)^T A = 0.
  CHECK_MATRIX_NEAR(gammaMatrix(L).transpose() * A, Vec4::Zero(), 1e-14);
  CHECK_MATRIX_NEAR(gammaMatrix(L).transpose() * B, Vec4::Zero(), 1e-14);
}

TEST_CASE("plane through a line and a point contains both", "[projective][unit]") {
  const Vec3 p(1.0, -2.0, 3.5), q(-0.5, 1.0, 2.0), x(0.2, 0.4, -1.0);
  const Vec6 L = joinPoints(hom(p), hom(q));
  const Vec4 A = joinLinePoint(L, hom(x, -1.5));
  for (const Vec3& y : {p, q, x}) CHECK(A.dot(hom(y)) == Approx(0.0).margin(1e-13));
  // Normal: (x - p) x (q - p) up to scale, and the line lies in the plane.
  CHECK(A.head<3>().normalized().cross((x - p).cross(q - p).normalized()).norm() ==
        Approx(0.0).margin(1e-14));
  CHECK_MATRIX_NEAR(gammaMatrix(L).transpose() * A, Vec4::Zero(), 1e-13);
  // A point on the line gives no plane.
  CHECK_MATRIX_NEAR(joinLinePoint(L, hom(p + 0.3 * (q - p))), Vec4::Zero(), 1e-13);
}

TEST_CASE("Gamma matrices: duality and antisymmetry and incidence identities", "[projective][unit]") {
  const Mat6 D = plueckerDuality();
  for (const Vec6& L : testLines()) {
    INFO("L = " << L.transpose());
    const Mat4 G = gammaMatrix(L), Gb = gammaBarMatrix(L);
    CHECK_MATRIX_NEAR(Gb, gammaMatrix(D * L), 0.0);
    CHECK_MATRIX_NEAR(G, -G.transpose(), 0.0);
    // Γ(L) Γ̄(L)^T = (Lh . L0) I, zero for a valid line: every point of L is on every plane
    // through L. Γ̄^T X and Γ^T A are bilinear with the stated Π forms.
    CHECK_MATRIX_NEAR(G * Gb.transpose(), L.head<3>().dot(L.tail<3>()) * Mat4::Identity(), 1e-13);
    for (const Vec4& X : testPoints()) {
      CHECK_MATRIX_NEAR(Gb.transpose() * X, -piMatrix(X).transpose() * D * L, 1e-13);
      CHECK_MATRIX_NEAR(G.transpose() * X, -piBarMatrix(X).transpose() * D * L, 1e-13);
    }
  }
}

TEST_CASE("incidence residuals vanish for true relations", "[projective][unit]") {
  const Vec3 r(0.5, 1.0, 4.0);
  const Vec6 L = joinPoints(hom(Vec3(1.0, 0.0, 3.0)), hom(r));
  const Vec6 M = joinPoints(hom(r, 3.0), hom(Vec3(-2.0, 1.0, 6.0)));
  CHECK(linesMeetResidual(L, M) == Approx(0.0).margin(1e-13));
  CHECK(std::abs(linesMeetResidual(L, joinPoints(hom(Vec3(0.0, 0.0, 0.0)), hom(Vec3(1.0, 5.0, 2.0))))) > 0.1);
  const Vec4 A = planeThrough(Vec3(0.0, 0.6, 0.8), r);
  CHECK(pointOnPlaneResidual(hom(r, -2.0), A) == Approx(0.0).margin(1e-14));
  CHECK_MATRIX_NEAR(pointOnLineResidual(hom(r), M), Vec4::Zero(), 1e-13);
  // Parallel lines meet at infinity.
  const Vec6 P = joinPoints(hom(Vec3(0.0, 0.0, 0.0)), hom(Vec3(1.0, 1.0, 1.0)));
  const Vec6 Q = joinPoints(hom(Vec3(2.0, 0.0, 0.0)), hom(Vec3(3.0, 1.0, 1.0)));
  CHECK(linesMeetResidual(P, Q) == Approx(0.0).margin(1e-14));
}

// ---- Jacobians ---------------------------------------------------------------------------

TEST_CASE("construction Jacobians match central differences", "[projective][jacobian]") {
  for (const Vec4& X : testPoints()) {
    for (const Vec4& Y : testPoints()) {
      Mat64 J_X, J_Y;
      joinPoints(X, Y, &J_X, &J_Y);
      CHECK_MATRIX_NEAR(J_X, numericJacobian([&](const Vec4& x) -> Vec6 { return joinPoints(x, Y); }, X), 1e-8);
      CHECK_MATRIX_NEAR(J_Y, numericJacobian([&](const Vec4& y) -> Vec6 { return joinPoints(X, y); }, Y), 1e-8);
    }
  }
  for (const Vec6& L : testLines()) {
    INFO("L = " << L.transpose());
    for (const Vec4& X : testPoints()) {
      Mat46 J_L;
      Mat4 J_X;
      joinLinePoint(L, X, &J_L, &J_X);
      CHECK_MATRIX_NEAR(J_L, numericJacobian([&](const Vec6& l) -> Vec4 { return joinLinePoint(l, X); }, L), 1e-8);
      CHECK_MATRIX_NEAR(J_X, numericJacobian([&](const Vec4& x) -> Vec4 { return joinLinePoint(L, x); }, X), 1e-8);
      Mat4 Jr_X;
      Mat46 Jr_L;
      pointOnLineResidual(X, L, &Jr_X, &Jr_L);
      CHECK_MATRIX_NEAR(Jr_L, numericJacobian([&](const Vec6& l) -> Vec4 { return pointOnLineResidual(X, l); }, L), 1e-8);
      CHECK_MATRIX_NEAR(Jr_X, numericJacobian([&](const Vec4& x) -> Vec4 { return pointOnLineResidual(x, L); }, X), 1e-8);
    }
    for (const Vec4& A : testPlanes()) {
      Mat46 J_L;
      Mat4 J_A;
      meetLinePlane(L, A, &J_L, &J_A);
      CHECK_MATRIX_NEAR(J_L, numericJacobian([&](const Vec6& l) -> Vec4 { return meetLinePlane(l, A); }, L), 1e-8);
      CHECK_MATRIX_NEAR(J_A, numericJacobian([&](const Vec4& a) -> Vec4 { return meetLinePlane(L, a); }, A), 1e-8);
    }
    for (const Vec6& M : testLines()) {
      Eigen::Matrix<double, 1, 6> J_L, J_M;
      linesMeetResidual(L, M, &J_L, &J_M);
      CHECK_MATRIX_NEAR(J_L, numericJacobian([&](const Vec6& l) { return scalar(linesMeetResidual(l, M)); }, L), 1e-8);
      CHECK_MATRIX_NEAR(J_M, numericJacobian([&](const Vec6& m) { return scalar(linesMeetResidual(L, m)); }, M), 1e-8);
    }
  }
  for (const Vec4& A : testPlanes()) {
    for (const Vec4& B : testPlanes()) {
      Mat64 J_A, J_B;
      meetPlanes(A, B, &J_A, &J_B);
      CHECK_MATRIX_NEAR(J_A, numericJacobian([&](const Vec4& a) -> Vec6 { return meetPlanes(a, B); }, A), 1e-8);
      CHECK_MATRIX_NEAR(J_B, numericJacobian([&](const Vec4& b) -> Vec6 { return meetPlanes(A, b); }, B), 1e-8);
    }
    for (const Vec4& X : testPoints()) {
      Eigen::Matrix<double, 1, 4> J_X, J_A;
      pointOnPlaneResidual(X, A, &J_X, &J_A);
      CHECK_MATRIX_NEAR(J_X, numericJacobian([&](const Vec4& x) { return scalar(pointOnPlaneResidual(x, A)); }, X), 1e-8);
      CHECK_MATRIX_NEAR(J_A, numericJacobian([&](const Vec4& a) { return scalar(pointOnPlaneResidual(X, a)); }, A), 1e-8);
    }
  }
}

TEST_CASE("spherical normalisation Jacobian and normalised covariances", "[projective][jacobian]") {
  for (const Vec4& X : testPoints()) {
    Mat4 J;
    const Vec4 Xn = sphericalNormalize<4>(X, &J);
    CHECK(Xn.norm() == Approx(1.0).epsilon(1e-15));
    CHECK_MATRIX_NEAR(J, numericJacobian([](const Vec4& x) -> Vec4 { return sphericalNormalize<4>(x); }, X), 1e-8);
  }
  for (const Vec6& L : testLines()) {
    Mat6 J;
    sphericalNormalize<6>(L, &J);
    CHECK_MATRIX_NEAR(J, numericJacobian([](const Vec6& l) -> Vec6 { return sphericalNormalize<6>(l); }, L), 1e-8);
  }
  // A normalised line's covariance has no radial part and none across the Plücker quadric,
  // even when the input covariance is full rank.
  slam::Rng rng(11);
  Mat6 S;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) S(i, j) = rng.normal();
  const UncertainLine L{testLines()[0], S * S.transpose()};
  const UncertainLine Ln = normalized(L);
  CHECK(Ln.L.norm() == Approx(1.0).epsilon(1e-15));
  CHECK_MATRIX_NEAR(Ln.cov * Ln.L, Vec6::Zero(), 1e-12);
  CHECK_MATRIX_NEAR(Ln.cov * (plueckerDuality() * Ln.L), Vec6::Zero(), 1e-12);
  const UncertainPoint Xn = normalized(euclideanPoint(Vec3(1.0, 2.0, 3.0), Mat3::Identity()));
  CHECK_MATRIX_NEAR(Xn.cov * Xn.X, Vec4::Zero(), 1e-15);
  CHECK(Xn.cov.trace() > 0.0);
}

TEST_CASE("uncertain constructions propagate J Sigma J^T of both inputs", "[projective][unit]") {
  slam::Rng rng(3);
  const UncertainPoint X = euclideanPoint(Vec3(1.0, -2.0, 3.5), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainPoint Y = euclideanPoint(Vec3(-0.5, 1.0, 2.0), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainPoint Z = euclideanPoint(Vec3(0.2, 0.4, -1.0), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainLine L = join(X, Y);
  const Mat64 PX = piMatrix(X.X), PY = piMatrix(Y.X);
  CHECK_MATRIX_NEAR(L.cov, PX * Y.cov * PX.transpose() + PY * X.cov * PY.transpose(), 1e-15);
  // The covariance of a join of points is tangent to the Plücker quadric (rank 5 at most).
  CHECK_MATRIX_NEAR(L.cov * (plueckerDuality() * L.L), Vec6::Zero(), 1e-14);
  const UncertainPlane A = join(L, Z);
  CHECK_MATRIX_NEAR(A.A, joinLinePoint(L.L, Z.X), 0.0);
  CHECK(A.cov.ldlt().isPositive());
  const UncertainPoint W = meet(L, A);  // L lies in A: the meet degenerates to zero
  CHECK_MATRIX_NEAR(W.X, Vec4::Zero(), 1e-12);
  const UncertainPlane B = join(join(X, Z), Y);
  const UncertainLine M = meet(A, B);
  CHECK(M.L.norm() > 0.0);
  CHECK_MATRIX_NEAR(M.cov, M.cov.transpose(), 0.0);
}

// ---- incidence tests: rank, scale invariance, degenerate inputs ---------------------------

TEST_CASE("point-on-line covariance has rank 2 at true incidence", "[projective][unit]") {
  slam::Rng rng(5);
  const UncertainPoint P = euclideanPoint(Vec3(1.0, -2.0, 3.5), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainPoint Q = euclideanPoint(Vec3(-0.5, 1.0, 2.0), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainLine L = normalized(join(P, Q));
  const UncertainPoint X = normalized(euclideanPoint(Vec3(2.5, -5.0, 5.0), slam_test::randomCov3(rng, 0.01, 0.1)));
  Mat4 J_X;
  Mat46 J_L;
  const Vec4 d = pointOnLineResidual(X.X, L.L, &J_X, &J_L);
  CHECK_MATRIX_NEAR(d, Vec4::Zero(), 1e-14);
  const Mat4 S = J_X * X.cov * J_X.transpose() + J_L * L.cov * J_L.transpose();
  const Vec4 lambda = Eigen::SelfAdjointEigenSolver<Mat4>(S).eigenvalues();
  INFO("eigenvalues " << lambda.transpose());
  CHECK(std::abs(lambda(1)) < 1e-14 * lambda(3));
  CHECK(lambda(2) > 1e-3 * lambda(3));
  // Both variations lie in the pencil of planes through L: Γ(L) S = 0.
  CHECK_MATRIX_NEAR(gammaMatrix(L.L) * S, Mat4::Zero(), 1e-14 * S.norm());
}

TEST_CASE("incidence statistics do not depend on homogeneous scale", "[projective][unit]") {
  slam::Rng rng(8);
  const UncertainPoint P = euclideanPoint(Vec3(1.0, -2.0, 3.5), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainPoint Q = euclideanPoint(Vec3(-0.5, 1.0, 2.0), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainPoint R = euclideanPoint(Vec3(0.5, 0.5, 0.5), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainPoint X = euclideanPoint(Vec3(2.6, -4.9, 5.1), slam_test::randomCov3(rng, 0.01, 0.1));
  const UncertainLine L = join(P, Q);
  const UncertainLine M = join(R, X);
  const UncertainPlane A = join(L, R);
  const IncidenceTest t0 = pointOnLine(X, L);
  const IncidenceTest m0 = linesMeet(L, M);
  const IncidenceTest a0 = pointOnPlane(X, A);
  REQUIRE(t0.ok);
  REQUIRE(m0.ok);
  REQUIRE(a0.ok);
  CHECK(t0.dof == 2);
  CHECK(m0.dof == 1);
  CHECK(a0.dof == 1);
  CHECK(t0.T > 0.0);
  for (double s : {7.0, -3.0}) {
    const UncertainPoint Xs{s * X.X, s * s * X.cov};
    const UncertainLine Ls{-2.0 * s * L.L, 4.0 * s * s * L.cov};
    const UncertainPlane As{s * A.A, s * s * A.cov};
    CHECK(pointOnLine(Xs, L).T == Approx(t0.T).epsilon(1e-10));
    CHECK(pointOnLine(X, Ls).T == Approx(t0.T).epsilon(1e-10));
    CHECK(linesMeet(Ls, M).T == Approx(m0.T).epsilon(1e-10));
    CHECK(pointOnPlane(Xs, As).T == Approx(a0.T).epsilon(1e-10));
  }
}

TEST_CASE("incidence tests report a singular covariance", "[projective][unit]") {
  const UncertainPoint X = euclideanPoint(Vec3(1.0, 2.0, 3.0), Mat3::Zero());
  const UncertainLine L{joinPoints(hom(Vec3::Zero()), hom(Vec3(1.0, 2.0, 3.5))), Mat6::Zero()};
  CHECK_FALSE(pointOnLine(X, L).ok);
  CHECK_FALSE(linesMeet(L, L).ok);
  CHECK_FALSE(pointOnPlane(X, UncertainPlane{}).ok);
  // Rank 1 is not enough for a 2-dof test.
  Mat4 S = Mat4::Zero();
  S(0, 0) = 1.0;
  Mat4 W;
  CHECK_FALSE(truncatedPseudoInverse(S, 2, &W));
  REQUIRE(truncatedPseudoInverse(S, 1, &W));
  CHECK_MATRIX_NEAR(W, S, 0.0);
  S(1, 1) = NAN;
  CHECK_FALSE(truncatedPseudoInverse(S, 1, &W));
}

TEST_CASE("truncated pseudo-inverse keeps the dof largest eigenvalues", "[projective][unit]") {
  Mat4 V = Eigen::HouseholderQR<Mat4>((Mat4() << 1, 2, 0, 1, 0, 1, 3, 0, 2, 0, 1, 1, 1, 1, 0, 2).finished())
               .householderQ();
  const Vec4 lambda(1e-20, 1e-9, 2.0, 5.0);
  const Mat4 S = V * lambda.asDiagonal() * V.transpose();
  Mat4 W;
  REQUIRE(truncatedPseudoInverse(S, 2, &W));
  const Mat4 expected = V.col(2) * V.col(2).transpose() / 2.0 + V.col(3) * V.col(3).transpose() / 5.0;
  CHECK_MATRIX_NEAR(W, expected, 1e-12);
  REQUIRE(truncatedPseudoInverse(S, 3, &W));  // 1e-9 / 5 is above the 1e-12 floor
  CHECK_FALSE(truncatedPseudoInverse(S, 4, &W));
}

// ---- statistics on simulated data --------------------------------------------------------

TEST_CASE("point-on-line statistic is chi-square(2) for a true incidence", "[projective][statistical]") {
  slam::Rng rng(20240601);
  std::vector<double> T;
  T.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    // A line of points p, q 1-4 m apart, 3-8 m from the origin, and a point of it.
    const Vec3 p = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(3, 8));
    const Vec3 u = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 q = p + rng.uniform(1.0, 4.0) * u;
    const Vec3 x = p + rng.uniform(-1.0, 2.0) * (q - p);
    const Mat3 Sp = slam_test::randomCov3(rng, 0.005, 0.05);
    const Mat3 Sq = slam_test::randomCov3(rng, 0.005, 0.05);
    const Mat3 Sx = slam_test::randomCov3(rng, 0.005, 0.05);
    const UncertainPoint P = euclideanPoint(p + slam_test::gaussian<3>(rng, Sp), Sp);
    const UncertainPoint Q = euclideanPoint(q + slam_test::gaussian<3>(rng, Sq), Sq);
    UncertainPoint X = euclideanPoint(x + slam_test::gaussian<3>(rng, Sx), Sx);
    // An arbitrary homogeneous scale, which the test must not see.
    const double s = rng.uniform(0.5, 3.0) * (rng.bernoulli(0.5) ? 1.0 : -1.0);
    X = UncertainPoint{s * X.X, s * s * X.cov};
    const IncidenceTest t = pointOnLine(X, join(P, Q));
    REQUIRE(t.ok);
    T.push_back(t.T);
  }
  slam_test::checkChiSquare(T, 2);
}

TEST_CASE("lines-meet statistic is chi-square(1) for two intersecting lines", "[projective][statistical]") {
  slam::Rng rng(777);
  std::vector<double> T;
  T.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const Vec3 r = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(3, 8));
    const Vec3 u1 = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 u2 = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 pts[4] = {r + rng.uniform(-2.0, 0.5) * u1, r + rng.uniform(1.0, 3.0) * u1,
                         r + rng.uniform(-2.0, 0.5) * u2, r + rng.uniform(1.0, 3.0) * u2};
    UncertainPoint P[4];
    for (int i = 0; i < 4; ++i) {
      const Mat3 S = slam_test::randomCov3(rng, 0.005, 0.05);
      P[i] = euclideanPoint(pts[i] + slam_test::gaussian<3>(rng, S), S);
    }
    const IncidenceTest t = linesMeet(join(P[0], P[1]), join(P[2], P[3]));
    REQUIRE(t.ok);
    T.push_back(t.T);
  }
  slam_test::checkChiSquare(T, 1);
}

TEST_CASE("point-on-plane statistic is chi-square(1) for a point of the plane", "[projective][statistical]") {
  slam::Rng rng(4242);
  std::vector<double> T;
  T.reserve(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    // The plane of three points 1-3 m apart; a point of it.
    const Vec3 a = Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(3, 8));
    const Vec3 b = a + rng.uniform(1.0, 3.0) * Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 c = a + rng.uniform(1.0, 3.0) * Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 x = a + rng.uniform(-0.5, 1.5) * (b - a) + rng.uniform(-0.5, 1.5) * (c - a);
    UncertainPoint P[4];
    const Vec3 pts[4] = {a, b, c, x};
    for (int i = 0; i < 4; ++i) {
      const Mat3 S = slam_test::randomCov3(rng, 0.005, 0.05);
      P[i] = euclideanPoint(pts[i] + slam_test::gaussian<3>(rng, S), S);
    }
    const IncidenceTest t = pointOnPlane(P[3], join(join(P[0], P[1]), P[2]));
    REQUIRE(t.ok);
    T.push_back(t.T);
  }
  slam_test::checkChiSquare(T, 1);
}

TEST_CASE("point-on-line test rejects a point 0.3 m off the line", "[projective][statistical]") {
  slam::Rng rng(99);
  const double threshold = slam_test::chiSquareQuantile(2, 0.95);
  const Mat3 S = 0.02 * 0.02 * Mat3::Identity();
  int rejected = 0;
  constexpr int kTrials = 1000;
  for (int k = 0; k < kTrials; ++k) {
    const Vec3 p(0.0, 0.0, 5.0), q(2.0, 0.0, 5.0);
    const Vec3 x(1.0, 0.3, 5.0);  // 0.3 m off, perpendicular to the line
    const UncertainPoint P = euclideanPoint(p + slam_test::gaussian<3>(rng, S), S);
    const UncertainPoint Q = euclideanPoint(q + slam_test::gaussian<3>(rng, S), S);
    const UncertainPoint X = euclideanPoint(x + slam_test::gaussian<3>(rng, S), S);
    rejected += pointOnLine(X, join(P, Q)).T > threshold ? 1 : 0;
  }
  CHECK(rejected == kTrials);
}
