// Bearing-only tracker: the robocentric constant-velocity model, its pixel and its world
// form with their Jacobians, and the 7-state EKF built on them. Equations: docs/bot.md.
#include "slam/bot/bearing_only_tracker.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "slam/ekf/ekf_update.hpp"
#include "slam/landmarks/camera_ray.hpp"
#include "slam/landmarks/inverse_scaling.hpp"

namespace slam {

EgoMotion egoMotionBetween(const SE3& T_wc_a, const SE3& T_wc_b, double dt, Mat6* J_tau_a, Mat6* J_tau_b) {
  assert(dt > 0.0);
  // p_w = R_a p_a + t_a = R_b p_b + t_b  =>  p_b = R_b^T R_a p_a + R_b^T (t_a - t_b).
  EgoMotion m;
  m.R = T_wc_b.R.transpose() * T_wc_a.R;
  m.T = T_wc_b.R.transpose() * (T_wc_a.t - T_wc_b.t);
  m.dt = dt;
  const Mat3 RbT = T_wc_b.R.transpose();
  m.up = RbT.col(2);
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
  initModes();
}

BearingOnlyTracker::BearingOnlyTracker(const Pinhole& cam, const BotOptions& options, const Vec7& x, const Mat7& P)
    : cam_(cam), options_(options), x_(x), P_(0.5 * (P + P.transpose())) {
  initModes();
}

void botPredictMoments(Vec7* x, Mat7* P, const EgoMotion& m, double sigma_h, double sigma_v) {
  Mat7 J_x;
  Eigen::Matrix<double, 7, 6> J_m;
  Eigen::Matrix<double, 7, 3> J_a;
  using I = BotStateIndex;
  // The acceleration enters scaled by w (J_a is proportional to w): its covariance uses the
  // second moment E[w^2] = w^2 + P_ww rather than w^2, which would vanish at w = 0.
  const double w = (*x)(I::w);
  const double w2 = w * w + std::max((*P)(I::w, I::w), 0.0);
  *x = botPredict(*x, m, Vec3::Zero(), &J_x, &J_m, &J_a);
  Eigen::Matrix<double, 7, 3> G = Eigen::Matrix<double, 7, 3>::Zero();  // J_a / w
  G.block<3, 3>(I::X, 0) = (0.5 * m.dt * m.dt) * m.R;
  G.block<3, 3>(I::u, 0) = m.dt * m.R;
  Mat7 Pn;
  if (sigma_v < 0.0) {
    const double qa = sigma_h * sigma_h * w2;
    Pn = J_x * (*P) * J_x.transpose() + qa * (G * G.transpose());
  } else {
    // Horizontal and vertical parts, the acceleration drawn in C_k coordinates where world
    // up is R^T up (up given in C_{k+1}).
    assert(m.up.norm() > 0.5 && "process noise with a vertical part needs EgoMotion::up");
    const Vec3 up_k = m.R.transpose() * m.up.normalized();
    const Mat3 Qa = (sigma_h * sigma_h) * Mat3::Identity() + (sigma_v * sigma_v - sigma_h * sigma_h) * (up_k * up_k.transpose());
    Pn = J_x * (*P) * J_x.transpose() + w2 * (G * Qa * G.transpose());
  }
  if (!m.cov.isZero(0.0)) Pn.noalias() += J_m * m.cov * J_m.transpose();
  *P = 0.5 * (Pn + Pn.transpose());
}

Eigen::MatrixXd botModeTransitions(const std::vector<BotMotionMode>& modes, double dt) {
  const int n = static_cast<int>(modes.size());
  Eigen::MatrixXd T(n, n);
  for (int i = 0; i < n; ++i) {
    assert(modes[static_cast<std::size_t>(i)].sojourn > 0.0);
    const double stay = n == 1 ? 1.0 : std::exp(-dt / modes[static_cast<std::size_t>(i)].sojourn);
    for (int j = 0; j < n; ++j) T(i, j) = i == j ? stay : (1.0 - stay) / (n - 1);
  }
  return T;
}

namespace {

// Rescales a homogeneous state (and its covariance) to the scale of a reference: the same
// target, lambda x with lambda = (X_ref . X) / |X|^2, so that the states of the IMM's modes
// can be averaged entry by entry (section 16).
void alignScale(const Vec7& ref, Vec7* x, Mat7* P) {
  const Vec3 X = x->head<3>();
  const double n2 = X.squaredNorm();
  if (!(n2 > 0.0)) return;
  const double lambda = ref.head<3>().dot(X) / n2;
  if (!(lambda > 0.0) || !std::isfinite(lambda)) return;
  *x *= lambda;
  *P *= lambda * lambda;
}

}  // namespace

void BearingOnlyTracker::initModes() {
  const std::size_t n = options_.modes.size();
  if (n < 2) return;
  modes_.assign(n, Mode{x_, P_});
  // The stationary distribution of the mode chain: proportional to the sojourn times.
  double total = 0.0;
  for (const BotMotionMode& md : options_.modes) total += md.sojourn;
  mu_.clear();
  for (const BotMotionMode& md : options_.modes) mu_.push_back(md.sojourn / total);
}

void BearingOnlyTracker::combine() {
  for (std::size_t j = 1; j < modes_.size(); ++j) alignScale(modes_[0].x, &modes_[j].x, &modes_[j].P);
  x_.setZero();
  for (std::size_t j = 0; j < modes_.size(); ++j) x_ += mu_[j] * modes_[j].x;
  P_.setZero();
  for (std::size_t j = 0; j < modes_.size(); ++j) {
    const Vec7 d = modes_[j].x - x_;
    P_ += mu_[j] * (modes_[j].P + d * d.transpose());
  }
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

void BearingOnlyTracker::predict(const EgoMotion& m) {
  if (modes_.empty()) {
    botPredictMoments(&x_, &P_, m, options_.sigma_acc, options_.sigma_acc_vertical);
    return;
  }
  // IMM (Bar-Shalom, Li, Kirubarajan, sec. 11.6): mix, then predict each mode with its noise.
  const int n = static_cast<int>(modes_.size());
  const Eigen::MatrixXd T = botModeTransitions(options_.modes, m.dt);
  std::vector<double> c(static_cast<std::size_t>(n), 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) c[static_cast<std::size_t>(j)] += T(i, j) * mu_[static_cast<std::size_t>(i)];
  std::vector<Mode> mixed(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    const std::size_t uj = static_cast<std::size_t>(j);
    Vec7 x0 = Vec7::Zero();
    std::vector<double> wij(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      wij[ui] = c[uj] > 0.0 ? T(i, j) * mu_[ui] / c[uj] : (i == j ? 1.0 : 0.0);
      x0 += wij[ui] * modes_[ui].x;
    }
    Mat7 P0 = Mat7::Zero();
    for (int i = 0; i < n; ++i) {
      const std::size_t ui = static_cast<std::size_t>(i);
      const Vec7 d = modes_[ui].x - x0;
      P0 += wij[ui] * (modes_[ui].P + d * d.transpose());
    }
    mixed[uj] = Mode{x0, 0.5 * (P0 + P0.transpose())};
  }
  for (int j = 0; j < n; ++j) {
    const std::size_t uj = static_cast<std::size_t>(j);
    const BotMotionMode& md = options_.modes[uj];
    botPredictMoments(&mixed[uj].x, &mixed[uj].P, m, md.sigma_acc, md.sigma_acc_vertical);
  }
  modes_ = std::move(mixed);
  double total = 0.0;
  for (double v : c) total += v;
  for (int j = 0; j < n; ++j) mu_[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j)] / total;
  combine();
}

namespace {

// The EKF update of one model's moments with the pixel uv: fills r (in_front, ok, chi2) and,
// unless the gate (quantile > 0) rejects it, applies it (r.accepted). log_likelihood (if not
// null): log N(nu; 0, S) without the constant, for the IMM's mode probabilities.
void updateMoments(const Pinhole& cam, Vec7* x, Mat7* Pm, const Eigen::Vector2d& uv, double sigma_px,
                   double quantile, BearingOnlyTracker::UpdateResult* r, double* log_likelihood = nullptr) {
  Eigen::Vector2d h;
  Eigen::Matrix<double, 2, 7> H;
  if (!botMeasure(cam, *x, &h, &H)) {
    r->in_front = false;
    return;
  }
  const Eigen::Vector2d nu = uv - h;
  const Eigen::Matrix<double, 7, 2> PHt = (*Pm) * H.transpose();
  const Eigen::Matrix2d Rm = (sigma_px * sigma_px) * Eigen::Matrix2d::Identity();
  Eigen::Matrix2d S = H * PHt + Rm;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix2d> llt(S);
  if (llt.info() != Eigen::Success) {
    r->ok = false;
    return;
  }
  r->chi2 = nu.dot(llt.solve(nu));
  if (quantile > 0.0 && !(r->chi2 <= quantile)) return;
  if (log_likelihood) {
    const Eigen::Matrix2d L = llt.matrixL();
    *log_likelihood = -0.5 * r->chi2 - std::log(L(0, 0) * L(1, 1));
  }

  // K = P H^T S^-1 from the factor; Joseph form (I - K H) P (I - K H)^T + K R K^T keeps P
  // positive semi-definite under rounding, which matters here because P is close to singular
  // along the homogeneous scale. 7 x 7, so the dense identity costs nothing.
  const Eigen::Matrix<double, 7, 2> K = llt.solve(PHt.transpose()).transpose();
  *x += K * nu;
  const Mat7 A = Mat7::Identity() - K * H;
  const Mat7 P = A * (*Pm) * A.transpose() + K * Rm * K.transpose();
  *Pm = 0.5 * (P + P.transpose());
  r->accepted = true;
}

}  // namespace

BearingOnlyTracker::UpdateResult BearingOnlyTracker::update(const Eigen::Vector2d& uv, double sigma_px) {
  assert(sigma_px > 0.0);
  UpdateResult r;
  const double quantile = chiSquare2Quantile(options_.gate_probability);
  if (modes_.empty()) {
    updateMoments(cam_, &x_, &P_, uv, sigma_px, quantile, &r);
    return r;
  }
  // IMM: gated (and reported) on the mixture's moments; if it passes, every mode is updated
  // and weighed by its likelihood. A mode that cannot use it (behind, S not positive
  // definite) keeps its state and gets likelihood 0.
  Vec7 x = x_;
  Mat7 P = P_;
  updateMoments(cam_, &x, &P, uv, sigma_px, quantile, &r);
  if (!r.accepted) return r;
  const std::size_t n = modes_.size();
  std::vector<double> ll(n, -std::numeric_limits<double>::infinity());
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < n; ++j) {
    UpdateResult rj;
    updateMoments(cam_, &modes_[j].x, &modes_[j].P, uv, sigma_px, 0.0, &rj, &ll[j]);
    if (!rj.accepted) ll[j] = -std::numeric_limits<double>::infinity();
    best = std::max(best, ll[j]);
  }
  if (!std::isfinite(best)) {
    r.accepted = false;  // no mode could use it: nothing was applied
    return r;
  }
  {
    double total = 0.0;
    for (std::size_t j = 0; j < n; ++j) total += (mu_[j] *= std::exp(ll[j] - best));
    if (total > 0.0)
      for (double& v : mu_) v /= total;
  }
  combine();
  return r;
}

bool BearingOnlyTracker::healthy() const {
  if (!x_.allFinite() || !P_.allFinite()) return false;
  for (const Mode& md : modes_)
    if (!md.x.allFinite() || !md.P.allFinite() || (md.P.diagonal().array() < 0.0).any()) return false;
  if ((P_.diagonal().array() < 0.0).any()) return false;
  const double scale = P_.cwiseAbs().maxCoeff();
  return (P_ - P_.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
}

}  // namespace slam
