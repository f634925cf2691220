#include "sim/process_motion.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "slam/geometry/quaternion.hpp"

namespace sim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector4d;

ProcessModelMotion::ProcessModelMotion(const JitterConfig& cfg, double frame_rate, int frames, slam::Rng& rng)
    : rate_(frame_rate), dt_(1.0 / frame_rate) {
  assert(cfg.linear_acc >= 0.0 && cfg.angular_acc >= 0.0);
  assert(frame_rate > 0.0 && frames >= 1);
  const auto n = static_cast<std::size_t>(frames);
  d_.assign(n, Vector3d::Zero());
  u_.assign(n, Vector3d::Zero());
  w_.assign(n, Vector3d::Zero());
  q_.assign(n, Vector4d(1.0, 0.0, 0.0, 0.0));
  dv_.reserve(n - 1);
  dw_.reserve(n - 1);
  // The filter's impulse covariance (slam::impulseCovariance): sd sigma * dt per axis.
  const double s_v = cfg.linear_acc * dt_, s_w = cfg.angular_acc * dt_;
  for (std::size_t k = 1; k < n; ++k) {
    Vector3d V, W;
    for (int i = 0; i < 3; ++i) V(i) = rng.normal();
    for (int i = 0; i < 3; ++i) W(i) = rng.normal();
    dv_.push_back(s_v * V);
    dw_.push_back(s_w * W);
    u_[k] = u_[k - 1] + dv_.back();
    w_[k] = w_[k - 1] + dw_.back();
    d_[k] = d_[k - 1] + u_[k] * dt_;
    q_[k] = slam::quatNormalize(slam::quatMultiply(q_[k - 1], slam::quatFromRotationVector(w_[k] * dt_)));
  }
}

ProcessMotionSample ProcessModelMotion::at(double t) const {
  ProcessMotionSample s;
  assert(!std::isinf(t));
  if (!(t > 0.0)) return s;  // identity at and before t = 0 (and for NaN)
  const long last = static_cast<long>(d_.size()) - 1;
  // k: the frame that ends the interval (t_{k-1}, t_k] holding t, with t_k = k / rate computed
  // as World::time() does, so that frame times hit the stored states exactly.
  long k = static_cast<long>(std::ceil(t * rate_));
  while (k > 1 && static_cast<double>(k - 1) / rate_ >= t) --k;
  while (static_cast<double>(k) / rate_ < t) ++k;
  k = std::max(k, 1L);
  if (k <= last && static_cast<double>(k) / rate_ == t) {
    const auto i = static_cast<std::size_t>(k);
    s.d_c = d_[i];
    s.u_c = u_[i];
    s.E = slam::quatToRotation(q_[i]);
    s.w = w_[i];
    return s;
  }
  // Past the last frame the last interval's velocity continues.
  const auto j = static_cast<std::size_t>(std::min(k, last + 1) - 1);  // start frame of the interval
  const auto iv = static_cast<std::size_t>(std::min(k, last));          // frame whose velocity applies
  const double tau = t - static_cast<double>(j) / rate_;
  s.u_c = u_[iv];
  s.w = w_[iv];
  s.d_c = d_[j] + s.u_c * tau;
  s.E = slam::quatToRotation(
      slam::quatNormalize(slam::quatMultiply(q_[j], slam::quatFromRotationVector(s.w * tau))));
  return s;
}

CameraState applyProcessMotion(const CameraState& base, const ProcessMotionSample& s) {
  const Matrix3d& R_b = base.T_wc.R;
  const Vector3d& w_b = base.omega_c;
  const Vector3d& al_b = base.alpha_c;
  const Vector3d& d = s.d_c;
  const Vector3d& u = s.u_c;
  const Vector3d w_b_in_c = s.E.transpose() * w_b;
  CameraState c;
  c.t = base.t;
  c.T_wc.t = base.T_wc.t + R_b * d;
  c.T_wc.R = R_b * s.E;
  c.v_w = base.v_w + R_b * (w_b.cross(d) + u);
  c.a_w = base.a_w + R_b * (w_b.cross(w_b.cross(d)) + al_b.cross(d) + 2.0 * w_b.cross(u));
  c.omega_c = w_b_in_c + s.w;
  c.alpha_c = s.E.transpose() * al_b + w_b_in_c.cross(s.w);
  return c;
}

}  // namespace sim
