// Uncertain projective geometry in 3D: homogeneous points, planes and Plücker lines with
// covariances, their joins and meets with first-order covariance propagation, and incidence
// tests (point on line, two lines meeting, point on plane) as chi-square statistics.
// Formulas after Heuel & Förstner (CVPR 2001) and Förstner & Wrobel (2016); the signs used
// here, the derivations and the handling of singular covariances are in docs/projective.md.
#pragma once

#include <Eigen/Dense>
#include <cmath>

#include "slam/geometry/se3.hpp"
#include "slam/geometry/so3.hpp"

namespace slam {

// Same aliases as slam/geometry/quaternion.hpp (an alias may be redeclared to the same type).
using Vec4 = Eigen::Vector4d;
using Mat4 = Eigen::Matrix4d;
using Mat64 = Eigen::Matrix<double, 6, 4>;
using Mat46 = Eigen::Matrix<double, 4, 6>;

// Conventions (all homogeneous, defined up to a non-zero scale):
//   point X = [X0 ; Xh]: X0 (3) the Euclidean part, Xh the scale; the world point is X0 / Xh.
//   plane A = [Ah ; A0]: Ah (3) the normal, A0 the offset; X lies on A iff A^T X = 0.
//   line  L = [Lh ; L0]: Lh (3) the direction, L0 (3) the moment. The join of X and Y is
//         Lh = Xh Y0 - Yh X0, L0 = X0 x Y0, so for Euclidean p, q: Lh = q - p, L0 = p x Lh.
//         A valid line satisfies the Plücker constraint Lh . L0 = 0.

/// A homogeneous 3D point with its 4x4 covariance (singular in general: a Euclidean point
/// [p ; 1] has no variance along the scale, a normalised one none along X).
struct UncertainPoint {
  Vec4 X = Vec4(0.0, 0.0, 0.0, 1.0);  ///< [X0 ; Xh]; world point X0 / Xh [m]
  Mat4 cov = Mat4::Zero();            ///< covariance of X (4x4, positive semi-definite)
};

/// A homogeneous plane with its 4x4 covariance.
struct UncertainPlane {
  Vec4 A = Vec4(0.0, 0.0, 1.0, 0.0);  ///< [Ah ; A0]: normal and offset, Ah . x + A0 = 0 [m]
  Mat4 cov = Mat4::Zero();            ///< covariance of A (4x4, positive semi-definite)
};

/// A Plücker line with its 6x6 covariance.
struct UncertainLine {
  Vec6 L = Vec6::Zero();    ///< [Lh ; L0]: direction and moment (L0 = point x direction)
  Mat6 cov = Mat6::Zero();  ///< covariance of L (6x6, positive semi-definite)
};

// ---- the bilinear matrices --------------------------------------------------------------

/// Π(X) = [Xh I, -X0 ; [X0]x, 0] (6x4): the join X ^ Y = Π(X) Y = -Π(Y) X.
Mat64 piMatrix(const Vec4& X);

/// Π̄(A) = [[Ah]x, 0 ; A0 I, -Ah] (6x4) = D Π(A): the line of two planes
/// A n B = Π̄(A) B = -Π̄(B) A = [Ah x Bh ; A0 Bh - B0 Ah] (direction Ah x Bh).
Mat64 piBarMatrix(const Vec4& A);

/// Γ(L) = [[L0]x, Lh ; -Lh^T, 0] (4x4, antisymmetric): the point where L meets plane A is
/// L n A = Γ(L)^T A = [Ah x L0 - A0 Lh ; Lh . Ah]. L lies in A iff Γ(L)^T A = 0.
Mat4 gammaMatrix(const Vec6& L);

/// Γ̄(L) = Γ(D L) = [[Lh]x, L0 ; -L0^T, 0] (4x4, antisymmetric): the plane through L and X
/// is L ^ X = Γ̄(L)^T X = [X0 x Lh - Xh L0 ; L0 . X0]; X lies on L iff Γ̄(L)^T X = 0.
Mat4 gammaBarMatrix(const Vec6& L);

/// D = [0 I ; I 0] (6x6): lines L and M meet iff L^T D M = 0; L^T D L = 2 Lh . L0 = 0 is
/// the Plücker constraint.
Mat6 plueckerDuality();

// ---- constructions on plain vectors, with Jacobians --------------------------------------

/// L = X ^ Y = Π(X) Y.  J_L_X = -Π(Y), J_L_Y = Π(X).
Vec6 joinPoints(const Vec4& X, const Vec4& Y, Mat64* J_L_X = nullptr, Mat64* J_L_Y = nullptr);

/// A = L ^ X = Γ̄(L)^T X, the plane through L and X.
/// J_A_L = -Π(X)^T D, J_A_X = Γ̄(L)^T.
Vec4 joinLinePoint(const Vec6& L, const Vec4& X, Mat46* J_A_L = nullptr, Mat4* J_A_X = nullptr);

/// X = L n A = Γ(L)^T A, the point where L meets A.
/// J_X_L = -Π̄(A)^T D, J_X_A = Γ(L)^T.
Vec4 meetLinePlane(const Vec6& L, const Vec4& A, Mat46* J_X_L = nullptr, Mat4* J_X_A = nullptr);

/// L = A n B = Π̄(A) B, the line of two planes.  J_L_A = -Π̄(B), J_L_B = Π̄(A).
Vec6 meetPlanes(const Vec4& A, const Vec4& B, Mat64* J_L_A = nullptr, Mat64* J_L_B = nullptr);

// ---- constructions of uncertain entities (independent inputs, first order) -------------

/// Line through two points: Σ_L = Π(X) Σ_Y Π(X)^T + Π(Y) Σ_X Π(Y)^T.
UncertainLine join(const UncertainPoint& X, const UncertainPoint& Y);
/// Plane through a line and a point: Σ_A = J_A_L Σ_L J_A_L^T + Γ̄(L)^T Σ_X Γ̄(L).
UncertainPlane join(const UncertainLine& L, const UncertainPoint& X);
/// Point where a line meets a plane: Σ_X = J_X_L Σ_L J_X_L^T + Γ(L)^T Σ_A Γ(L).
UncertainPoint meet(const UncertainLine& L, const UncertainPlane& A);
/// Line of two planes: Σ_L = Π̄(A) Σ_B Π̄(A)^T + Π̄(B) Σ_A Π̄(B)^T.
UncertainLine meet(const UncertainPlane& A, const UncertainPlane& B);

// ---- normalisation --------------------------------------------------------------------

/// x / |x| and its Jacobian J_xn_x = (I - xn xn^T) / |x| (rank n - 1: no radial part).
/// x must be non-zero.
template <int N>
Eigen::Matrix<double, N, 1> sphericalNormalize(const Eigen::Matrix<double, N, 1>& x,
                                               Eigen::Matrix<double, N, N>* J_xn_x = nullptr) {
  const double n = x.norm();
  const Eigen::Matrix<double, N, 1> xn = x / n;
  if (J_xn_x) {
    *J_xn_x = (Eigen::Matrix<double, N, N>::Identity() - xn * xn.transpose()) / n;
  }
  return xn;
}

/// Spherically normalised point: X / |X|, cov J Σ J^T with J = (I - Xn Xn^T) / |X|.
UncertainPoint normalized(const UncertainPoint& X);
/// Spherically normalised plane, as for the point.
UncertainPlane normalized(const UncertainPlane& A);
/// Spherically normalised line L / |L|; its covariance is in addition projected off the
/// normal D Ln of the Plücker quadric, P J Σ J^T P with P = I - n n^T / |n|^2, n = D Ln, so
/// that it only varies along valid lines (the rank argument of the incidence tests needs
/// this). The value itself is not corrected onto the quadric.
UncertainLine normalized(const UncertainLine& L);

/// [p ; 1] with covariance blockdiag(cov, 0).
UncertainPoint euclideanPoint(const Vec3& p, const Mat3& cov);

// ---- incidence tests --------------------------------------------------------------------

/// Outcome of an incidence test: T = d^T Σ_d^+ d, chi-square with dof degrees of freedom
/// when the relation holds and the inputs are Gaussian with the stated covariances.
struct IncidenceTest {
  double T = NAN;   ///< test statistic (dimensionless); compare with chi2_dof quantiles
  int dof = 0;      ///< degrees of freedom: the rank of the relation
  bool ok = false;  ///< false if Σ_d is numerically of rank below dof (or not finite)
};

/// Residual of "X on L": d = Γ̄(L)^T X (4 equations of rank 2).
/// J_d_X = Γ̄(L)^T, J_d_L = -Π(X)^T D.
Vec4 pointOnLineResidual(const Vec4& X, const Vec6& L, Mat4* J_d_X = nullptr,
                         Mat46* J_d_L = nullptr);
/// Residual of "L and M meet": d = L^T D M.  J_d_L = (D M)^T, J_d_M = (D L)^T.
double linesMeetResidual(const Vec6& L, const Vec6& M, Eigen::Matrix<double, 1, 6>* J_d_L = nullptr,
                         Eigen::Matrix<double, 1, 6>* J_d_M = nullptr);
/// Residual of "X on A": d = A^T X.  J_d_X = A^T, J_d_A = X^T.
double pointOnPlaneResidual(const Vec4& X, const Vec4& A, Eigen::Matrix<double, 1, 4>* J_d_X = nullptr,
                            Eigen::Matrix<double, 1, 4>* J_d_A = nullptr);

/// Pseudo-inverse of the symmetric PSD S truncated to its `rank` largest eigenvalues:
/// W = sum_{i<rank} u_i u_i^T / λ_i. Returns false (W untouched) when λ_rank (the rank-th
/// largest) is below rel_floor λ_1, or any of them is not finite or not positive.
bool truncatedPseudoInverse(const Mat4& S, int rank, Mat4* W, double rel_floor = 1e-12);

/// X on L: both inputs normalised (so the result does not depend on their homogeneous
/// scale), d = Γ̄(L)^T X, Σ_d = Γ̄^T Σ_X Γ̄ + J_d_L Σ_L J_d_L^T, T = d^T W d with W the
/// rank-2 truncated pseudo-inverse; dof 2.
IncidenceTest pointOnLine(const UncertainPoint& X, const UncertainLine& L);
/// L and M meet: d = L^T D M on the normalised lines, T = d^2 / var(d); dof 1.
IncidenceTest linesMeet(const UncertainLine& L, const UncertainLine& M);
/// X on A: d = A^T X on the normalised entities, T = d^2 / var(d); dof 1.
IncidenceTest pointOnPlane(const UncertainPoint& X, const UncertainPlane& A);

}  // namespace slam
