// Posterior Cramér-Rao bound of bearing-only tracking: the tracker's prior in Cartesian
// coordinates and the information recursion of Tichavsky, Muravchik and Nehorai (1998) for
// linear-Gaussian dynamics and a nonlinear measurement. Derivation: docs/observability.md.
#include "slam/observability/pcrb.hpp"

#include <Eigen/Dense>
#include <cassert>
#include <cmath>

namespace slam {

namespace {

// Inverse of a symmetric positive definite matrix through Cholesky of its unit-diagonal
// scaling A = S B S, S = diag(sqrt(A_ii)): B has the smallest condition number among the
// diagonal scalings up to a factor n (van der Sluis), so the information matrix, whose
// lateral and depth entries differ by many orders, loses no digits to its units.
Mat6 spdInverse(const Mat6& A) {
  Vec6 s;
  for (int i = 0; i < 6; ++i) {
    assert(A(i, i) > 0.0);
    s(i) = 1.0 / std::sqrt(A(i, i));
  }
  const Mat6 B = s.asDiagonal() * A * s.asDiagonal();
  const Eigen::LLT<Mat6> llt(B);
  assert(llt.info() == Eigen::Success);
  Mat6 inv = s.asDiagonal() * llt.solve(Mat6::Identity()) * s.asDiagonal();
  return 0.5 * (inv + inv.transpose());
}

}  // namespace

Mat6 botPriorCartesian(const Pinhole& cam, const BotOptions& options, const Eigen::Vector3d& p_c_true,
                       double sigma_px) {
  assert(p_c_true.z() > 0.0);
  // The tracker's state at the truth: X' on the z = 1 plane, w = 1 / depth.
  const double w = 1.0 / p_c_true.z();
  const Vec3 X = p_c_true * w;
  // X' = backProject(uv): pixel noise enters the first two components only.
  Eigen::Matrix<double, 3, 2> J_X_uv;
  backProject(cam, project(cam, p_c_true), &J_X_uv);
  const Mat3 cov_X = sigma_px * sigma_px * J_X_uv * J_X_uv.transpose();
  // p_c = X' / w:  J_p_X = I / w,  J_p_w = -X' / w^2.
  const Mat3 J_p_X = Mat3::Identity() / w;
  const Vec3 J_p_w = -X / (w * w);
  const double var_w = options.inverse_depth_sigma * options.inverse_depth_sigma;

  Mat6 P = Mat6::Zero();
  P.topLeftCorner<3, 3>() = J_p_X * cov_X * J_p_X.transpose() + var_w * J_p_w * J_p_w.transpose();
  P.bottomRightCorner<3, 3>() = options.sigma_velocity * options.sigma_velocity * Mat3::Identity();
  return 0.5 * (P + P.transpose());
}

Vec6 cartesianTargetPredict(const Vec6& z, const EgoMotion& m, const Eigen::Vector3d& a, Mat6* J_next_z,
                            Mat6* J_next_m, Eigen::Matrix<double, 6, 3>* J_next_a) {
  const double dt = m.dt;
  const Vec3 p = z.head<3>();
  const Vec3 v = z.tail<3>();
  const Vec3 p_moved = p + v * dt + 0.5 * dt * dt * a;  // target in frame k after its motion
  const Vec3 v_moved = v + a * dt;
  Vec6 next;
  next << m.R * p_moved + m.T, m.R * v_moved;

  if (J_next_z != nullptr) {
    J_next_z->setZero();
    J_next_z->topLeftCorner<3, 3>() = m.R;
    J_next_z->topRightCorner<3, 3>() = m.R * dt;
    J_next_z->bottomRightCorner<3, 3>() = m.R;
  }
  if (J_next_m != nullptr) {
    // R Exp(dtheta) q = R q + R (dtheta x q) = R q - R [q]x dtheta to first order.
    J_next_m->setZero();
    J_next_m->topLeftCorner<3, 3>() = Mat3::Identity();
    J_next_m->topRightCorner<3, 3>() = -m.R * hat(p_moved);
    J_next_m->bottomRightCorner<3, 3>() = -m.R * hat(v_moved);
  }
  if (J_next_a != nullptr) {
    J_next_a->topRows<3>() = 0.5 * dt * dt * m.R;
    J_next_a->bottomRows<3>() = dt * m.R;
  }
  return next;
}

PosteriorCrb::PosteriorCrb(const Pinhole& cam, const Mat6& prior_cov, double sigma_acc)
    : cam_(cam), sigma_acc_(sigma_acc), J_(spdInverse(prior_cov)) {
  assert(sigma_acc >= 0.0);
}

void PosteriorCrb::predict(const EgoMotion& m) {
  assert(m.cov.isZero(0.0));
  predict(m, Vec6::Zero());
}

void PosteriorCrb::predict(const EgoMotion& m, const Vec6& z_true) {
  // Linear dynamics z+ = F z + G a (+ J_m tau): Tichavsky et al.'s recursion
  // J+ = D22 - D21 (J + D11)^-1 D12 with D11 = F^T Q^-1 F, D12 = D21^T = -F^T Q^-1 and
  // D22 = Q^-1 + H^T R^-1 H reduces by the matrix inversion lemma to
  // J+ = (Q + F J^-1 F^T)^-1 + H^T R^-1 H, which needs no inverse of Q, so a singular Q
  // (sigma_acc = 0, or noise in only some directions) is fine. The H term is added by update().
  Mat6 F;
  Mat6 J_m;
  Eigen::Matrix<double, 6, 3> G;
  cartesianTargetPredict(z_true, m, Vec3::Zero(), &F, &J_m, &G);
  Mat6 Q = sigma_acc_ * sigma_acc_ * G * G.transpose();
  if (!m.cov.isZero(0.0)) {
    Q += J_m * m.cov * J_m.transpose();
  }
  const Mat6 P = spdInverse(J_);
  J_ = spdInverse(F * P * F.transpose() + Q);
}

void PosteriorCrb::update(const Eigen::Vector3d& p_c_true, double sigma_px) {
  assert(p_c_true.z() > 0.0 && sigma_px > 0.0);
  Eigen::Matrix<double, 2, 3> H;
  project(cam_, p_c_true, &H);
  J_.topLeftCorner<3, 3>() += H.transpose() * H / (sigma_px * sigma_px);
  J_ = 0.5 * (J_ + J_.transpose());
}

Mat6 PosteriorCrb::bound() const { return spdInverse(J_); }

double PosteriorCrb::positionRmseBound() const { return std::sqrt(bound().topLeftCorner<3, 3>().trace()); }

double PosteriorCrb::velocityRmseBound() const { return std::sqrt(bound().bottomRightCorner<3, 3>().trace()); }

}  // namespace slam
