// Pseudo-linear bearing-only model and the QR-accumulated observability matrix. The
// equations and the choice of the rank tolerance are in docs/observability.md.
#include "slam/observability/observability.hpp"

#include <Eigen/Dense>
#include <cassert>
#include <cmath>
#include <limits>

namespace slam {

Mat7 pseudoLinearTransition(const EgoMotion& m) {
  // X'+ = R X' + T w + R dt u,  w+ = w,  u+ = R u   (u = w v, a = 0): the tracker's
  // step multiplied out, which is linear in s = [X' w u].
  Mat7 F = Mat7::Zero();
  F.block<3, 3>(0, 0) = m.R;
  F.block<3, 1>(0, 3) = m.T;
  F.block<3, 3>(0, 4) = m.R * m.dt;
  F(3, 3) = 1.0;
  F.block<3, 3>(4, 4) = m.R;
  return F;
}

Eigen::Matrix<double, 2, 7> pseudoLinearRows(const Eigen::Vector2d& xy) {
  // x = X'/Z' and y = Y'/Z' cleared of the denominator: X' - x Z' = 0, Y' - y Z' = 0.
  Eigen::Matrix<double, 2, 7> H = Eigen::Matrix<double, 2, 7>::Zero();
  H(0, 0) = 1.0;
  H(0, 2) = -xy.x();
  H(1, 1) = 1.0;
  H(1, 2) = -xy.y();
  return H;
}

Vec7 pseudoLinearState(const Eigen::Vector3d& p_c, const Eigen::Vector3d& v_c) {
  assert(p_c.z() != 0.0);
  const double w = 1.0 / p_c.z();
  Vec7 s;
  s << p_c * w, w, v_c * w;
  return s;
}

ObservabilityAccumulator::ObservabilityAccumulator(const ObservabilityOptions& options) : options_(options) {
  assert(options_.rank_tolerance > 0.0 && options_.rank_tolerance < 1.0);
}

void ObservabilityAccumulator::addMotion(const EgoMotion& m) { Phi_ = pseudoLinearTransition(m) * Phi_; }

void ObservabilityAccumulator::addBearing(const Eigen::Vector2d& xy) {
  // [R_k ; H Phi] = Q [R_{k+1} ; 0]: the new factor satisfies
  // R_{k+1}^T R_{k+1} = R_k^T R_k + (H Phi)^T (H Phi) = O_{k+1}^T O_{k+1}, and Householder
  // QR is column-wise backward stable, so the later column scaling loses nothing.
  Eigen::Matrix<double, 9, 7> stacked;
  stacked.topRows<7>() = R_;
  stacked.bottomRows<2>() = pseudoLinearRows(xy) * Phi_;
  const Eigen::HouseholderQR<Eigen::Matrix<double, 9, 7>> qr(stacked);
  R_ = qr.matrixQR().topRows<7>().triangularView<Eigen::Upper>();
  ++bearings_;
}

ObservabilityReport ObservabilityAccumulator::report(const Vec7* reference) const {
  ObservabilityReport out;
  out.bearings = bearings_;
  out.null_angle = std::numeric_limits<double>::quiet_NaN();

  // ||O e_i|| = ||R e_i|| because O = Q R with orthonormal Q. A zero column (e.g. w before
  // the camera has translated) is left unscaled: it carries no information either way.
  out.column_norms = R_.colwise().norm().transpose();
  Vec7 d;
  for (int i = 0; i < 7; ++i) {
    d(i) = out.column_norms(i) > 0.0 ? 1.0 / out.column_norms(i) : 1.0;
  }

  // O D and R D have the same singular values and right singular vectors. (Dynamic size:
  // the fixed-size 7x7 JacobiSVD trips a false -Wmaybe-uninitialized in GCC 12.)
  const Eigen::MatrixXd RD = R_ * d.asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(RD, Eigen::ComputeFullV);
  out.singular_values = svd.singularValues();
  const double s_max = out.singular_values(0);
  if (s_max > 0.0) {
    for (int i = 0; i < 7; ++i) {
      if (out.singular_values(i) > options_.rank_tolerance * s_max) {
        ++out.rank;
      }
    }
    out.index = out.singular_values(5) / s_max;
  }

  const Vec7 y_null = svd.matrixV().col(6);  // unit norm in the equilibrated coordinates
  const Vec7 s_null = d.asDiagonal() * y_null;
  out.null_vector = s_null / s_null.norm();

  if (reference != nullptr) {
    // Angle between D^-1 s_ref and y_null, sign-free; atan2 keeps the digits of tiny angles
    // that acos(cos) would lose.
    Vec7 y_ref;
    for (int i = 0; i < 7; ++i) {
      y_ref(i) = out.column_norms(i) > 0.0 ? out.column_norms(i) * (*reference)(i) : (*reference)(i);
    }
    const double along = std::abs(y_ref.dot(y_null));
    const double across = (y_ref - y_ref.dot(y_null) * y_null).norm();
    out.null_angle = std::atan2(across, along);
  }
  return out;
}

}  // namespace slam
