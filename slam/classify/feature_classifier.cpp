#include "slam/classify/feature_classifier.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "slam/geometry/epipolar.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/geometry/ray_bundle.hpp"
#include "slam/geometry/viewing_ray.hpp"
#include "slam/util/chi_square.hpp"

namespace slam {

const char* motionClassName(MotionClass c) {
  switch (c) {
    case MotionClass::Static: return "static";
    case MotionClass::Moving: return "moving";
    case MotionClass::Undecided: break;
  }
  return "undecided";
}

namespace {

// The epipolar statistic e^2 / var(e) of two observations, with the joint covariance P (12 x
// 12, POSE perturbations of both poses) and the pixels' noise. var(e) has the first-order
// terms and the bilinear pixel term: e = d2 . ((t1 - t2) x d1) is bilinear in the two pixels'
// noise, and near the epipole, where the first-order terms vanish, n2^T M n1 with
// M = (R2 K^-1 S)^T [t1 - t2]x (R1 K^-1 S), S = [I ; 0], adds s1^2 s2^2 |M|_F^2.
// Without it the test alarms too often (measured 0.064 for alpha 0.05, static room).
bool epipolarStatistic(const Pinhole& cam, const SE3& T1, const Eigen::Vector2d& uv1, double s1, const SE3& T2,
                       const Eigen::Vector2d& uv2, double s2, const Eigen::Matrix<double, 12, 12>& P, double* T) {
  Eigen::Matrix<double, 1, 6> J1, J2;
  Eigen::Matrix<double, 1, 2> Ju1, Ju2;
  const double e = epipolarResidual(cam, T1, uv1, T2, uv2, &J1, &Ju1, &J2, &Ju2);
  Eigen::Matrix<double, 1, 12> J;
  J << J1, J2;
  Eigen::Matrix<double, 3, 2> KS = Eigen::Matrix<double, 3, 2>::Zero();
  KS(0, 0) = 1.0 / cam.fx;
  KS(1, 1) = 1.0 / cam.fy;
  const Eigen::Matrix2d M = (T2.R * KS).transpose() * hat(Vec3(T1.t - T2.t)) * (T1.R * KS);
  const double var = (J * P * J.transpose())(0, 0) + s1 * s1 * Ju1.squaredNorm() + s2 * s2 * Ju2.squaredNorm() +
                     s1 * s1 * s2 * s2 * M.squaredNorm();
  if (!(var > 0.0) || !std::isfinite(var)) return false;
  *T = e * e / var;
  return true;
}

}  // namespace

FeatureClassifier::FeatureClassifier(const Pinhole& cam, const ClassifierOptions& options)
    : cam_(cam), options_(options) {
  assert(options.alpha > 0.0 && options.alpha < 1.0);
  assert(options.rays >= 3);
  cos_parallax_ = std::cos(options.min_parallax_deg * M_PI / 180.0);
}

const ClassificationRecord& FeatureClassifier::observe(int id, int frame, const SE3& T_wc, const Mat6& P_pose,
                                                       const Eigen::Vector2d& uv, double sigma, int keyframe) {
  auto it = current_.find(id);
  if (it == current_.end()) {
    Candidate c;
    c.rec.id = id;
    c.rec.attempt = next_attempt_[id];
    if (c.rec.attempt > 0) c.rec.cause = next_cause_[id];
    c.rec.first_frame = frame;
    it = current_.emplace(id, std::move(c)).first;
  }
  Candidate& c = it->second;
  if (!c.rec.pending()) return c.rec;
  c.rec.last_frame = frame;

  KeptRay r;
  r.frame = frame;
  r.keyframe = keyframe;
  r.T_wc = T_wc;
  r.P_pose = P_pose;
  r.uv = uv;
  r.sigma = sigma;
  r.d_w = (T_wc.R * backProject(cam_, uv)).normalized();
  // A ray is due once it has turned by the parallax threshold from the last kept one (the
  // angle between the rays of a static point is its triangulation angle) and the camera has
  // travelled min_baseline. The observation that makes it due is not kept but the next one
  // is: the crossing selects a pixel whose noise happens to widen the angle, including noise
  // across the epipolar line, which is what the tests measure (kept at the crossing, the
  // epipolar test alarmed at 0.063 for alpha 0.05).
  const bool at_keyframe = !provider_ || keyframe >= 0;
  if (!c.rays.empty() && !c.ray_due)
    c.ray_due = r.d_w.dot(c.rays.back().d_w) <= cos_parallax_ &&
                (T_wc.t - c.rays.back().T_wc.t).norm() >= options_.min_baseline;
  if (c.ray_due && c.due_frame < 0) c.due_frame = frame;
  const bool keep = at_keyframe && (c.rays.empty() || (c.ray_due && c.due_frame < frame));
  if (keep) {
    c.ray_due = false;
    c.due_frame = -1;
    if (!provider_) r.line = viewingRay(cam_, T_wc, P_pose, uv, sigma);
    c.rays.push_back(r);
    c.rec.rays = static_cast<int>(c.rays.size());
    c.rec.parallax_deg = std::acos(std::clamp(c.rays.front().d_w.dot(r.d_w), -1.0, 1.0)) * 180.0 / M_PI;
    const int needed = options_.method == ClassifierOptions::Method::Epipolar ? 2 : options_.rays;
    if (c.rec.rays >= needed) provider_ ? decideCorrelated(&c, frame) : decide(&c, frame);
  }
  if (c.rec.pending() && frame - c.rec.first_frame >= options_.max_frames) {
    c.giveup_d_w = r.d_w;
    c.giveup_t_w = T_wc.t;
    c.rec.given_up = true;
    c.rec.decision_frame = frame;
    if (c.rec.reason.empty()) c.rec.reason = "parallax";
  }
  return c.rec;
}

void FeatureClassifier::decide(Candidate* c, int frame) {
  ClassificationRecord& rec = c->rec;
  if (options_.method == ClassifierOptions::Method::Epipolar) {
    const KeptRay& a = c->rays.front();
    const KeptRay& b = c->rays.back();
    Eigen::Matrix<double, 12, 12> P = Eigen::Matrix<double, 12, 12>::Zero();
    P.topLeftCorner<6, 6>() = a.P_pose;
    P.bottomRightCorner<6, 6>() = b.P_pose;
    double T = NAN;
    if (!epipolarStatistic(cam_, a.T_wc, a.uv, a.sigma, b.T_wc, b.uv, b.sigma, P, &T)) {
      rec.reason = "conditioning";
      c->rays.pop_back();
      rec.rays = static_cast<int>(c->rays.size());
      return;
    }
    rec.T = T;
    rec.dof = 1;
  } else {
    std::vector<UncertainLine> lines;
    lines.reserve(c->rays.size());
    for (const KeptRay& r : c->rays) lines.push_back(r.line);
    RayBundleOptions bo;
    bo.max_condition = options_.max_condition;
    const RayBundleResult b = intersectRays(lines, bo);
    if (!b.ok) {
      // Poor conditioning (near-parallel rays): wait for a ray with more parallax.
      rec.reason = "conditioning";
      c->rays.pop_back();
      rec.rays = static_cast<int>(c->rays.size());
      return;
    }
    rec.T = b.T;
    rec.dof = b.dof;
    std::vector<SE3> poses;
    for (const KeptRay& r : c->rays) poses.push_back(r.T_wc);
    finish(c, frame, poses, &b.p_w);
    return;
  }
  finish(c, frame, {}, nullptr);
}

void FeatureClassifier::finish(Candidate* c, int frame, const std::vector<SE3>& poses, const Vec3* p_w) {
  ClassificationRecord& rec = c->rec;
  rec.reason.clear();
  // Lines meet behind a camera: no static point in front of the cameras explains them.
  if (p_w) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const double depth = (*p_w - poses[i].t).dot(poses[i].R.col(2));  // along the optical axis
      if (depth <= 0.0) {
        rec.reason = "behind";
        break;
      }
      if (depth < options_.min_depth) rec.reason = "near";
    }
  }
  rec.threshold = chiSquareQuantile(1.0 - options_.alpha, rec.dof);
  rec.decision_frame = frame;
  if (!rec.reason.empty() || !(rec.T <= rec.threshold)) {
    rec.decision = MotionClass::Moving;
  } else {
    rec.decision = MotionClass::Static;
  }
  c->rays.clear();  // decided: the rays are not needed any more
  c->rays.shrink_to_fit();
}

void FeatureClassifier::decideCorrelated(Candidate* c, int frame) {
  ClassificationRecord& rec = c->rec;
  const int n = static_cast<int>(c->rays.size());
  std::vector<int> kf;
  for (const KeptRay& r : c->rays) kf.push_back(r.keyframe);
  std::vector<SE3> poses;
  Eigen::MatrixXd P;
  provider_(kf, &poses, &P);
  auto waitForParallax = [&]() {
    rec.reason = "conditioning";
    c->rays.pop_back();
    rec.rays = static_cast<int>(c->rays.size());
  };
  if (options_.method == ClassifierOptions::Method::Epipolar) {
    const KeptRay& a = c->rays.front();
    const KeptRay& b = c->rays.back();
    double T = NAN;
    if (!epipolarStatistic(cam_, poses.front(), a.uv, a.sigma, poses.back(), b.uv, b.sigma,
                           Eigen::Matrix<double, 12, 12>(P), &T))
      return waitForParallax();
    rec.T = T;
    rec.dof = 1;
    finish(c, frame, poses, nullptr);
    return;
  }
  // Rays from the keyframes' current pose estimates; their joint covariance from the poses'
  // joint covariance and each pixel's noise.
  std::vector<Vec6> lines(static_cast<std::size_t>(n));
  Eigen::MatrixXd J_L_pose = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  for (int i = 0; i < n; ++i) {
    const KeptRay& r = c->rays[static_cast<std::size_t>(i)];
    Mat6 Jp;
    Eigen::Matrix<double, 6, 2> Ju;
    lines[static_cast<std::size_t>(i)] = viewingRay(cam_, poses[static_cast<std::size_t>(i)], Mat6::Zero(), r.uv, 0.0, &Jp, &Ju).L;
    J_L_pose.block<6, 6>(6 * i, 6 * i) = Jp;
    cov.block<6, 6>(6 * i, 6 * i) = r.sigma * r.sigma * Ju * Ju.transpose();
  }
  cov += J_L_pose * P * J_L_pose.transpose();
  RayBundleOptions bo;
  bo.max_condition = options_.max_condition;
  const RayBundleResult b = intersectCorrelatedRays(lines, cov, bo);
  if (!b.ok) return waitForParallax();
  rec.T = b.T;
  rec.dof = b.dof;
  finish(c, frame, poses, &b.p_w);
}

void FeatureClassifier::dropKeyframe(int keyframe) {
  for (auto& [id, c] : current_) {
    if (!c.rec.pending()) continue;
    auto& v = c.rays;
    v.erase(std::remove_if(v.begin(), v.end(), [keyframe](const KeptRay& r) { return r.keyframe == keyframe; }), v.end());
    c.rec.rays = static_cast<int>(v.size());
  }
}

bool FeatureClassifier::keyframeInUse(int keyframe) const {
  for (const auto& [id, c] : current_)
    if (c.rec.pending())
      for (const KeptRay& r : c.rays)
        if (r.keyframe == keyframe) return true;
  return false;
}

void FeatureClassifier::restart(int id, const std::string& cause) {
  const auto it = current_.find(id);
  if (it == current_.end()) return;
  closed_.push_back(it->second.rec);
  next_attempt_[id] = it->second.rec.attempt + 1;
  next_cause_[id] = cause;
  current_.erase(it);
}

bool FeatureClassifier::reopenIfDue(int id, int frame, const SE3& T_wc, const Eigen::Vector2d& uv) {
  const auto it = current_.find(id);
  if (it == current_.end() || !it->second.rec.given_up) return false;
  const Candidate& c = it->second;
  std::string cause;
  if (options_.reopen_on_parallax) {
    // The parallax a decision takes: the kept rays after the first one, each after
    // min_parallax_deg of turn and min_baseline of travel. The turn of a static point's ray
    // since the give-up is parallax the new attempt did not have.
    const int steps = options_.method == ClassifierOptions::Method::Epipolar ? 1 : options_.rays - 1;
    const Eigen::Vector3d d_w = (T_wc.R * backProject(cam_, uv)).normalized();
    const double turn_deg = std::acos(std::clamp(d_w.dot(c.giveup_d_w), -1.0, 1.0)) * 180.0 / M_PI;
    const double travel = (T_wc.t - c.giveup_t_w).norm();
    if (turn_deg >= steps * options_.min_parallax_deg && travel >= steps * options_.min_baseline) cause = "parallax";
  }
  if (cause.empty() && options_.reopen_after_frames > 0 && frame - c.rec.decision_frame >= options_.reopen_after_frames)
    cause = "wait";
  if (cause.empty()) return false;
  restart(id, cause);
  return true;
}

MotionClass FeatureClassifier::decision(int id) const {
  const auto it = current_.find(id);
  return it == current_.end() ? MotionClass::Undecided : it->second.rec.decision;
}

const ClassificationRecord* FeatureClassifier::record(int id) const {
  const auto it = current_.find(id);
  return it == current_.end() ? nullptr : &it->second.rec;
}

int FeatureClassifier::pendingCount() const {
  int n = 0;
  for (const auto& [id, c] : current_) n += c.rec.pending() ? 1 : 0;
  return n;
}

std::vector<ClassificationRecord> FeatureClassifier::records() const {
  std::vector<ClassificationRecord> out = closed_;
  for (const auto& [id, c] : current_) out.push_back(c.rec);
  std::sort(out.begin(), out.end(), [](const ClassificationRecord& a, const ClassificationRecord& b) {
    return a.id != b.id ? a.id < b.id : a.attempt < b.attempt;
  });
  return out;
}

}  // namespace slam
