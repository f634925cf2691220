#include "sim/eval/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace sim::eval {

ErrorStatistics computeStatistics(const std::vector<double>& errors) {
  ErrorStatistics s;
  s.n = errors.size();
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  double sum = 0.0, sse = 0.0;
  s.min = errors[0];
  s.max = errors[0];
  for (double e : errors) {
    sum += e;
    sse += e * e;
    s.min = std::min(s.min, e);
    s.max = std::max(s.max, e);
  }
  s.mean = sum / n;
  s.sse = sse;
  s.rmse = std::sqrt(sse / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted = errors;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t m = sorted.size() / 2;
  s.median = sorted.size() % 2 == 1 ? sorted[m] : 0.5 * (sorted[m - 1] + sorted[m]);
  return s;
}

std::vector<double> apeTranslation(const Eigen::Matrix3Xd& p_ref, const Eigen::Matrix3Xd& p_est) {
  assert(p_ref.cols() == p_est.cols());
  std::vector<double> e(static_cast<std::size_t>(p_ref.cols()));
  for (Eigen::Index i = 0; i < p_ref.cols(); ++i) e[static_cast<std::size_t>(i)] = (p_ref.col(i) - p_est.col(i)).norm();
  return e;
}

std::vector<double> apeTranslation(const Trajectory& ref, const Trajectory& est) {
  assert(ref.size() == est.size());
  std::vector<double> e(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) e[i] = (ref.poses[i].t - est.poses[i].t).norm();
  return e;
}

double rotationAngleDeg(const slam::Mat3& R) {
  // sin(angle) = |vee(R - R^T)| / 2 and cos(angle) = (tr R - 1) / 2 for a rotation.
  const double s = 0.5 * slam::Vec3(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c) * 180.0 / M_PI;
}

std::vector<double> apeRotationDeg(const Trajectory& ref, const Trajectory& est) {
  assert(ref.size() == est.size());
  std::vector<double> e(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) e[i] = rotationAngleDeg(ref.poses[i].R.transpose() * est.poses[i].R);
  return e;
}

IndexPairs pairsByFrames(std::size_t n_poses, std::size_t delta) {
  assert(delta >= 1);
  IndexPairs pairs;
  for (std::size_t i = 0; i + delta < n_poses; i += delta) pairs.emplace_back(i, i + delta);
  return pairs;
}

IndexPairs pairsByPath(const std::vector<slam::SE3>& poses, double delta) {
  assert(delta > 0.0);
  std::vector<std::size_t> ids;
  double path = 0.0;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (k > 0) path += (poses[k].t - poses[k - 1].t).norm();
    if (path >= delta) {
      ids.push_back(k);
      path = 0.0;
    }
  }
  IndexPairs pairs;
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

namespace {

// A^-1 B for rigid transforms, with the inverse R^T as evo's relative_se3.
slam::SE3 relative(const slam::SE3& A, const slam::SE3& B) {
  slam::SE3 out;
  out.R = A.R.transpose() * B.R;
  out.t = A.R.transpose() * (B.t - A.t);
  return out;
}

}  // namespace

RpeResult rpeTranslation(const Trajectory& ref, const Trajectory& est, const RpeOptions& opt) {
  assert(ref.size() == est.size());
  RpeResult r;
  const std::vector<slam::SE3>& basis = opt.pairs_from_reference ? ref.poses : est.poses;
  if (opt.unit == DeltaUnit::kFrames) {
    r.pairs = pairsByFrames(basis.size(), static_cast<std::size_t>(std::llround(opt.delta)));
  } else {
    r.pairs = pairsByPath(basis, opt.delta);
  }
  r.errors.reserve(r.pairs.size());
  r.rotation_errors_deg.reserve(r.pairs.size());
  for (const auto& [i, j] : r.pairs) {
    const slam::SE3 Q_rel = relative(ref.poses[i], ref.poses[j]);
    const slam::SE3 P_rel = relative(est.poses[i], est.poses[j]);
    const slam::SE3 E = relative(Q_rel, P_rel);
    r.errors.push_back(E.t.norm());
    r.rotation_errors_deg.push_back(rotationAngleDeg(E.R));
  }
  return r;
}

}  // namespace sim::eval
