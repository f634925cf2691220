// Uncertain points, planes and lines; derivations in docs/projective.md.
#include "slam/geometry/projective.hpp"

namespace slam {

namespace {

// Swaps the two 3-blocks of the columns: M D for a matrix with 6 columns.
Mat46 timesD(const Mat46& M) {
  Mat46 out;
  out.leftCols<3>() = M.rightCols<3>();
  out.rightCols<3>() = M.leftCols<3>();
  return out;
}

Vec6 dualLine(const Vec6& L) {
  Vec6 out;
  out << L.tail<3>(), L.head<3>();
  return out;
}

template <class M>
M symmetrized(const M& S) {
  return 0.5 * (S + S.transpose());
}

// T = d^2 / var for the scalar relations; ok needs a positive finite variance.
IncidenceTest scalarTest(double d, double var) {
  IncidenceTest out;
  out.dof = 1;
  if (std::isfinite(var) && std::isfinite(d) && var > 0.0) {
    out.T = d * d / var;
    out.ok = true;
  }
  return out;
}

}  // namespace

Mat64 piMatrix(const Vec4& X) {
  const Vec3 X0 = X.head<3>();
  Mat64 P = Mat64::Zero();
  P.topLeftCorner<3, 3>() = X(3) * Mat3::Identity();
  P.topRightCorner<3, 1>() = -X0;
  P.bottomLeftCorner<3, 3>() = hat(X0);
  return P;
}

Mat64 piBarMatrix(const Vec4& A) {
  const Vec3 Ah = A.head<3>();
  Mat64 P = Mat64::Zero();
  P.topLeftCorner<3, 3>() = hat(Ah);
  P.bottomLeftCorner<3, 3>() = A(3) * Mat3::Identity();
  P.bottomRightCorner<3, 1>() = -Ah;
  return P;
}

Mat4 gammaMatrix(const Vec6& L) {
  Mat4 G = Mat4::Zero();
  G.topLeftCorner<3, 3>() = hat(L.tail<3>());
  G.topRightCorner<3, 1>() = L.head<3>();
  G.bottomLeftCorner<1, 3>() = -L.head<3>().transpose();
  return G;
}

Mat4 gammaBarMatrix(const Vec6& L) { return gammaMatrix(dualLine(L)); }

Mat6 plueckerDuality() {
  Mat6 D = Mat6::Zero();
  D.topRightCorner<3, 3>().setIdentity();
  D.bottomLeftCorner<3, 3>().setIdentity();
  return D;
}

Vec6 joinPoints(const Vec4& X, const Vec4& Y, Mat64* J_L_X, Mat64* J_L_Y) {
  const Mat64 PX = piMatrix(X);
  if (J_L_X) *J_L_X = -piMatrix(Y);
  if (J_L_Y) *J_L_Y = PX;
  return PX * Y;
}

Vec4 joinLinePoint(const Vec6& L, const Vec4& X, Mat46* J_A_L, Mat4* J_A_X) {
  const Mat4 GbT = gammaBarMatrix(L).transpose();
  // Bilinear in (L, X): Γ̄(L)^T X = -Π(X)^T D L, which gives the L-Jacobian.
  if (J_A_L) *J_A_L = -timesD(piMatrix(X).transpose());
  if (J_A_X) *J_A_X = GbT;
  return GbT * X;
}

Vec4 meetLinePlane(const Vec6& L, const Vec4& A, Mat46* J_X_L, Mat4* J_X_A) {
  const Mat4 GT = gammaMatrix(L).transpose();
  // Dual of joinLinePoint: Γ(L)^T A = -Π̄(A)^T D L.
  if (J_X_L) *J_X_L = -timesD(piBarMatrix(A).transpose());
  if (J_X_A) *J_X_A = GT;
  return GT * A;
}

Vec6 meetPlanes(const Vec4& A, const Vec4& B, Mat64* J_L_A, Mat64* J_L_B) {
  const Mat64 PA = piBarMatrix(A);
  if (J_L_A) *J_L_A = -piBarMatrix(B);
  if (J_L_B) *J_L_B = PA;
  return PA * B;
}

UncertainLine join(const UncertainPoint& X, const UncertainPoint& Y) {
  Mat64 J_X, J_Y;
  UncertainLine out;
  out.L = joinPoints(X.X, Y.X, &J_X, &J_Y);
  out.cov = symmetrized(Mat6(J_X * X.cov * J_X.transpose() + J_Y * Y.cov * J_Y.transpose()));
  return out;
}

UncertainPlane join(const UncertainLine& L, const UncertainPoint& X) {
  Mat46 J_L;
  Mat4 J_X;
  UncertainPlane out;
  out.A = joinLinePoint(L.L, X.X, &J_L, &J_X);
  out.cov = symmetrized(Mat4(J_L * L.cov * J_L.transpose() + J_X * X.cov * J_X.transpose()));
  return out;
}

UncertainPoint meet(const UncertainLine& L, const UncertainPlane& A) {
  Mat46 J_L;
  Mat4 J_A;
  UncertainPoint out;
  out.X = meetLinePlane(L.L, A.A, &J_L, &J_A);
  out.cov = symmetrized(Mat4(J_L * L.cov * J_L.transpose() + J_A * A.cov * J_A.transpose()));
  return out;
}

UncertainLine meet(const UncertainPlane& A, const UncertainPlane& B) {
  Mat64 J_A, J_B;
  UncertainLine out;
  out.L = meetPlanes(A.A, B.A, &J_A, &J_B);
  out.cov = symmetrized(Mat6(J_A * A.cov * J_A.transpose() + J_B * B.cov * J_B.transpose()));
  return out;
}

UncertainPoint normalized(const UncertainPoint& X) {
  Mat4 J;
  UncertainPoint out;
  out.X = sphericalNormalize<4>(X.X, &J);
  out.cov = symmetrized(Mat4(J * X.cov * J.transpose()));
  return out;
}

UncertainPlane normalized(const UncertainPlane& A) {
  Mat4 J;
  UncertainPlane out;
  out.A = sphericalNormalize<4>(A.A, &J);
  out.cov = symmetrized(Mat4(J * A.cov * J.transpose()));
  return out;
}

UncertainLine normalized(const UncertainLine& L) {
  Mat6 J;
  UncertainLine out;
  out.L = sphericalNormalize<6>(L.L, &J);
  // n = D Ln is the gradient of the constraint Ln^T D Ln / 2; removing it keeps the
  // covariance in the tangent space of the Plücker quadric. For a valid line n is also
  // orthogonal to Ln, so this projection and the radial one of J commute.
  const Vec6 n = dualLine(out.L);
  const Mat6 P = Mat6::Identity() - n * n.transpose() / n.squaredNorm();
  const Mat6 PJ = P * J;
  out.cov = symmetrized(Mat6(PJ * L.cov * PJ.transpose()));
  return out;
}

UncertainPoint euclideanPoint(const Vec3& p, const Mat3& cov) {
  UncertainPoint out;
  out.X << p, 1.0;
  out.cov.setZero();
  out.cov.topLeftCorner<3, 3>() = cov;
  return out;
}

Vec4 pointOnLineResidual(const Vec4& X, const Vec6& L, Mat4* J_d_X, Mat46* J_d_L) {
  Mat46 J_L;
  Mat4 J_X;
  const Vec4 d = joinLinePoint(L, X, &J_L, &J_X);
  if (J_d_X) *J_d_X = J_X;
  if (J_d_L) *J_d_L = J_L;
  return d;
}

double linesMeetResidual(const Vec6& L, const Vec6& M, Eigen::Matrix<double, 1, 6>* J_d_L,
                         Eigen::Matrix<double, 1, 6>* J_d_M) {
  const Vec6 DM = dualLine(M);
  if (J_d_L) *J_d_L = DM.transpose();
  if (J_d_M) *J_d_M = dualLine(L).transpose();
  return L.dot(DM);
}

double pointOnPlaneResidual(const Vec4& X, const Vec4& A, Eigen::Matrix<double, 1, 4>* J_d_X,
                            Eigen::Matrix<double, 1, 4>* J_d_A) {
  if (J_d_X) *J_d_X = A.transpose();
  if (J_d_A) *J_d_A = X.transpose();
  return A.dot(X);
}

bool truncatedPseudoInverse(const Mat4& S, int rank, Mat4* W, double rel_floor) {
  if (rank < 1 || rank > 4 || !S.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Mat4> es(symmetrized(S));
  if (es.info() != Eigen::Success) return false;
  // Eigenvalues ascending: the `rank` largest are the last ones.
  const Vec4& lambda = es.eigenvalues();
  const double l_max = lambda(3);
  const double l_keep = lambda(4 - rank);
  if (!std::isfinite(l_max) || !(l_max > 0.0) || !(l_keep >= rel_floor * l_max)) return false;
  Mat4 out = Mat4::Zero();
  for (int i = 4 - rank; i < 4; ++i) {
    const Vec4 u = es.eigenvectors().col(i);
    out += u * u.transpose() / lambda(i);
  }
  *W = out;
  return true;
}

IncidenceTest pointOnLine(const UncertainPoint& X_in, const UncertainLine& L_in) {
  const UncertainPoint X = normalized(X_in);
  const UncertainLine L = normalized(L_in);
  Mat4 J_X;
  Mat46 J_L;
  const Vec4 d = pointOnLineResidual(X.X, L.L, &J_X, &J_L);
  const Mat4 S = J_X * X.cov * J_X.transpose() + J_L * L.cov * J_L.transpose();
  IncidenceTest out;
  out.dof = 2;
  Mat4 W;
  if (truncatedPseudoInverse(S, out.dof, &W) && d.allFinite()) {
    out.T = d.dot(W * d);
    out.ok = true;
  }
  return out;
}

IncidenceTest linesMeet(const UncertainLine& L_in, const UncertainLine& M_in) {
  const UncertainLine L = normalized(L_in);
  const UncertainLine M = normalized(M_in);
  Eigen::Matrix<double, 1, 6> J_L, J_M;
  const double d = linesMeetResidual(L.L, M.L, &J_L, &J_M);
  const double var = (J_L * L.cov * J_L.transpose())(0, 0) + (J_M * M.cov * J_M.transpose())(0, 0);
  return scalarTest(d, var);
}

IncidenceTest pointOnPlane(const UncertainPoint& X_in, const UncertainPlane& A_in) {
  const UncertainPoint X = normalized(X_in);
  const UncertainPlane A = normalized(A_in);
  Eigen::Matrix<double, 1, 4> J_X, J_A;
  const double d = pointOnPlaneResidual(X.X, A.A, &J_X, &J_A);
  const double var = (J_X * X.cov * J_X.transpose())(0, 0) + (J_A * A.cov * J_A.transpose())(0, 0);
  return scalarTest(d, var);
}

}  // namespace slam
