// Bearing-only tracker: the robocentric constant-velocity model, its pixel and its world
// form with their Jacobians, and the 7-state EKF built on them. Equations: docs/bot.md.
#include "slam/bot/bearing_only_tracker.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "slam/ekf/ekf_update.hpp"
#include "slam/landmarks/camera_ray.hpp"
#include "slam/landmarks/inverse_scaling.hpp"

namespace slam {

EgoMotion egoMotionBetween(const SE3& T_wc_a, const SE3& T_wc_b, double dt, Mat6* J_tau_a, Mat6* J_tau_b) {
  assert(dt > 0.0);
  // p_w = R_a p_a + t_a = R_b p_b + t_b  =>  p_b = R_b^T R_a p_a + R_b^T (t_a - t_b).
  EgoMotion m;
  const Mat3 RbT = T_wc_b.R.transpose();
  m.R = RbT * T_wc_a.R;
  m.T = RbT * (T_wc_a.t - T_wc_b.t);
  m.dt = dt;
  // With a -> (R_a Exp(ta), t_a + pa), b -> (R_b Exp(tb), t_b + pb):
  //   R' = Exp(-tb) R Exp(ta) = R Exp(ta - R^T tb) to first order,
  //   T' = Exp(-tb) R_b^T (t_a - t_b + pa - pb) = T + R_b^T (pa - pb) + [T]x tb.
  if (J_tau_a) {
    J_tau_a->setZero();
    J_tau_a->topLeftCorner<3, 3>() = RbT;
    J_tau_a->bottomRightCorner<3, 3>() = Mat3::Identity();
  }
  if (J_tau_b) {
    J_tau_b->setZero();
    J_tau_b->topLeftCorner<3, 3>() = -RbT;
    J_tau_b->topRightCorner<3, 3>() = hat(m.T);
    J_tau_b->bottomRightCorner<3, 3>() = -m.R.transpose();
  }
  return m;
}

Vec7 botPredict(const Vec7& x, const EgoMotion& m, const Eigen::Vector3d& a, Mat7* J_x,
                Eigen::Matrix<double, 7, 6>* J_m, Eigen::Matrix<double, 7, 3>* J_a) {
  using I = BotStateIndex;
  const Vec3 X = x.segment<3>(I::X);
  const double w = x(I::w);
  const Vec3 u = x.segment<3>(I::u);
  const double dt = m.dt;

  // With u = w v the whole state is homogeneous (scaled by w) and the step is linear in it
  // for a = 0: the target's displacement w (v dt + a dt^2/2) = u dt + w a dt^2/2 and its
  // scaled velocity at the end of the step u + w a dt, both before the camera turns.
  const Vec3 q = X + u * dt + (0.5 * w * dt * dt) * a;
  const Vec3 u1 = u + (w * dt) * a;

  Vec7 out;
  out.segment<3>(I::X) = m.R * q + w * m.T;
  out(I::w) = w;
  out.segment<3>(I::u) = m.R * u1;

  if (J_x) {
    J_x->setZero();
    J_x->block<3, 3>(I::X, I::X) = m.R;
    J_x->block<3, 1>(I::X, I::w) = m.R * ((0.5 * dt * dt) * a) + m.T;
    J_x->block<3, 3>(I::X, I::u) = dt * m.R;
    (*J_x)(I::w, I::w) = 1.0;
    J_x->block<3, 1>(I::u, I::w) = m.R * (dt * a);
    J_x->block<3, 3>(I::u, I::u) = m.R;
  }
  if (J_m) {
    // R Exp(dtheta) q = R q - R [q]x dtheta + O(|dtheta|^2); T + dT enters scaled by w.
    J_m->setZero();
    J_m->block<3, 3>(I::X, 0) = w * Mat3::Identity();
    J_m->block<3, 3>(I::X, 3) = -m.R * hat(q);
    J_m->block<3, 3>(I::u, 3) = -m.R * hat(u1);
  }
  if (J_a) {
    J_a->setZero();
    J_a->block<3, 3>(I::X, 0) = (0.5 * w * dt * dt) * m.R;
    J_a->block<3, 3>(I::u, 0) = (w * dt) * m.R;
  }
  return out;
}

bool botMeasure(const Pinhole& cam, const Vec7& x, Eigen::Vector2d* uv, Eigen::Matrix<double, 2, 7>* J_uv_x) {
  using I = BotStateIndex;
  const Vec3 X = x.segment<3>(I::X);
  // p_c = X' / w lies in front when its z has the sign of w times Z'; the pixel does not
  // depend on the scale, so it is defined at w = 0 (a direction) and for w < 0.
  if (!(landmark_detail::scaleSign(x(I::w)) * X.z() > 0.0)) return false;
  Eigen::Matrix<double, 2, 3> J_uv_X;
  const Eigen::Vector2d pix = project(cam, X, J_uv_x ? &J_uv_X : nullptr);
  if (uv) *uv = pix;
  if (J_uv_x) {
    J_uv_x->setZero();
    J_uv_x->block<2, 3>(0, I::X) = J_uv_X;
  }
  return true;
}

bool botToWorld(const Vec7& x, const SE3& T_wc, Vec6* y, Eigen::Matrix<double, 6, 7>* J_y_x, Mat6* J_y_pose) {
  using I = BotStateIndex;
  assert(y != nullptr);
  const Vec3 X = x.segment<3>(I::X);
  const double w = x(I::w);
  const Vec3 u = x.segment<3>(I::u);
  if (!x.allFinite() || !(std::abs(w) > kInverseScalingFiniteRatio * X.norm())) return false;
  const double iw = 1.0 / w;
  const Vec3 p_c = X * iw;
  const Vec3 v_c = u * iw;
  y->head<3>() = T_wc.R * p_c + T_wc.t;
  y->tail<3>() = T_wc.R * v_c;
  if (J_y_x) {
    J_y_x->setZero();
    J_y_x->block<3, 3>(0, I::X) = iw * T_wc.R;
    J_y_x->block<3, 1>(0, I::w) = -iw * (T_wc.R * p_c);
    J_y_x->block<3, 1>(3, I::w) = -iw * (T_wc.R * v_c);
    J_y_x->block<3, 3>(3, I::u) = iw * T_wc.R;
  }
  if (J_y_pose) {
    // (R Exp(dtheta), t + dp): R Exp(dtheta) b = R b - R [b]x dtheta.
    J_y_pose->setZero();
    J_y_pose->block<3, 3>(0, 0) = Mat3::Identity();
    J_y_pose->block<3, 3>(0, 3) = -T_wc.R * hat(p_c);
    J_y_pose->block<3, 3>(3, 3) = -T_wc.R * hat(v_c);
  }
  return true;
}

BearingOnlyTracker::BearingOnlyTracker(const Pinhole& cam, const BotOptions& options, const Eigen::Vector2d& uv,
                                       double sigma_px, const Eigen::Vector3d& v0)
    : cam_(cam), options_(options) {
  assert(sigma_px >= 0.0 && options.inverse_depth_sigma >= 0.0 && options.sigma_velocity >= 0.0);
  assert(options.sigma_acc >= 0.0 && options.gate_probability > 0.0 && options.gate_probability <= 1.0);
  using I = BotStateIndex;
  Eigen::Matrix<double, 3, 2> J_ray_uv;
  x_.setZero();
  x_.segment<3>(I::X) = backProject(cam, uv, &J_ray_uv);
  const double w0 = options.inverse_depth_mean;
  x_(I::w) = w0;
  x_.segment<3>(I::u) = w0 * v0;
  // The ray is linear in the pixel, so its covariance is exact: J diag(s^2, s^2) J^T, with a
  // zero row and column for Z' = 1 (that pins the homogeneous scale at initialisation).
  // u = w v with w ~ N(w0, sw^2) and v ~ N(v0, sv^2 I) independent has, exactly,
  // cov(u) = w0^2 sv^2 I + sw^2 v0 v0^T + sw^2 sv^2 I and cov(u, w) = sw^2 v0.
  const double sw2 = options.inverse_depth_sigma * options.inverse_depth_sigma;
  const double sv2 = options.sigma_velocity * options.sigma_velocity;
  P_.setZero();
  P_.block<3, 3>(I::X, I::X) = (sigma_px * sigma_px) * (J_ray_uv * J_ray_uv.transpose());
  P_(I::w, I::w) = sw2;
  P_.block<3, 3>(I::u, I::u) = (w0 * w0 * sv2 + sw2 * sv2) * Mat3::Identity() + sw2 * (v0 * v0.transpose());
  P_.block<3, 1>(I::u, I::w) = sw2 * v0;
  P_.block<1, 3>(I::w, I::u) = sw2 * v0.transpose();
}

BearingOnlyTracker::BearingOnlyTracker(const Pinhole& cam, const BotOptions& options, const Vec7& x, const Mat7& P)
    : cam_(cam), options_(options), x_(x), P_(0.5 * (P + P.transpose())) {}

void BearingOnlyTracker::predict(const EgoMotion& m) {
  Mat7 J_x;
  Eigen::Matrix<double, 7, 6> J_m;
  Eigen::Matrix<double, 7, 3> J_a;
  using I = BotStateIndex;
  // The acceleration enters scaled by w (J_a is proportional to w): its covariance uses the
  // second moment E[w^2] = w^2 + P_ww rather than w^2, which would vanish at w = 0.
  const double w = x_(I::w);
  const double w2 = w * w + std::max(P_(I::w, I::w), 0.0);
  x_ = botPredict(x_, m, Vec3::Zero(), &J_x, &J_m, &J_a);
  Eigen::Matrix<double, 7, 3> G = Eigen::Matrix<double, 7, 3>::Zero();  // J_a / w
  G.block<3, 3>(I::X, 0) = (0.5 * m.dt * m.dt) * m.R;
  G.block<3, 3>(I::u, 0) = m.dt * m.R;
  const double qa = options_.sigma_acc * options_.sigma_acc * w2;
  Mat7 P = J_x * P_ * J_x.transpose() + qa * (G * G.transpose());
  if (!m.cov.isZero(0.0)) P.noalias() += J_m * m.cov * J_m.transpose();
  P_ = 0.5 * (P + P.transpose());
}

BearingOnlyTracker::UpdateResult BearingOnlyTracker::update(const Eigen::Vector2d& uv, double sigma_px) {
  assert(sigma_px > 0.0);
  UpdateResult r;
  Eigen::Vector2d h;
  Eigen::Matrix<double, 2, 7> H;
  if (!botMeasure(cam_, x_, &h, &H)) {
    r.in_front = false;
    return r;
  }
  const Eigen::Vector2d nu = uv - h;
  const Eigen::Matrix<double, 7, 2> PHt = P_ * H.transpose();
  const Eigen::Matrix2d Rm = (sigma_px * sigma_px) * Eigen::Matrix2d::Identity();
  Eigen::Matrix2d S = H * PHt + Rm;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success) {
    r.ok = false;
    return r;
  }
  r.chi2 = nu.dot(llt.solve(nu));
  if (!(r.chi2 <= chiSquare2Quantile(options_.gate_probability))) return r;

  // K = P H^T S^-1 from the factor; Joseph form (I - K H) P (I - K H)^T + K R K^T keeps P
  // positive semi-definite under rounding, which matters here because P is close to singular
  // along the homogeneous scale. 7 x 7, so the dense identity costs nothing.
  const Eigen::Matrix<double, 7, 2> K = llt.solve(PHt.transpose()).transpose();
  x_ += K * nu;
  const Mat7 A = Mat7::Identity() - K * H;
  const Mat7 P = A * P_ * A.transpose() + K * Rm * K.transpose();
  P_ = 0.5 * (P + P.transpose());
  r.accepted = true;
  return r;
}

bool BearingOnlyTracker::healthy() const {
  if (!x_.allFinite() || !P_.allFinite()) return false;
  if ((P_.diagonal().array() < 0.0).any()) return false;
  const double scale = P_.cwiseAbs().maxCoeff();
  return (P_ - P_.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
}

}  // namespace slam
