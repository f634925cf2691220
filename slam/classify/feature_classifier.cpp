#include "slam/classify/feature_classifier.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "slam/geometry/epipolar.hpp"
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

FeatureClassifier::FeatureClassifier(const Pinhole& cam, const ClassifierOptions& options)
    : cam_(cam), options_(options) {
  assert(options.alpha > 0.0 && options.alpha < 1.0);
  assert(options.rays >= 3);
  cos_parallax_ = std::cos(options.min_parallax_deg * M_PI / 180.0);
}

const ClassificationRecord& FeatureClassifier::observe(int id, int frame, const SE3& T_wc, const Mat6& P_pose,
                                                       const Eigen::Vector2d& uv, double sigma) {
  auto it = current_.find(id);
  if (it == current_.end()) {
    Candidate c;
    c.rec.id = id;
    c.rec.attempt = next_attempt_[id];
    c.rec.first_frame = frame;
    it = current_.emplace(id, std::move(c)).first;
  }
  Candidate& c = it->second;
  if (!c.rec.pending()) return c.rec;
  c.rec.last_frame = frame;

  KeptRay r;
  r.frame = frame;
  r.T_wc = T_wc;
  r.P_pose = P_pose;
  r.uv = uv;
  r.sigma = sigma;
  r.d_w = (T_wc.R * backProject(cam_, uv)).normalized();
  // A ray is kept once it has turned by the parallax threshold from the last kept one: the
  // angle between the rays of a static point is its triangulation angle.
  const bool keep = c.rays.empty() || r.d_w.dot(c.rays.back().d_w) <= cos_parallax_;
  if (keep) {
    r.line = viewingRay(cam_, T_wc, P_pose, uv, sigma);
    c.rays.push_back(r);
    c.rec.rays = static_cast<int>(c.rays.size());
    c.rec.parallax_deg = std::acos(std::clamp(c.rays.front().d_w.dot(r.d_w), -1.0, 1.0)) * 180.0 / M_PI;
    const int needed = options_.method == ClassifierOptions::Method::Epipolar ? 2 : options_.rays;
    if (c.rec.rays >= needed) decide(&c, frame);
  }
  if (c.rec.pending() && frame - c.rec.first_frame >= options_.max_frames) {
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
    const EpipolarTest e = epipolarTest(cam_, a.T_wc, a.P_pose, a.uv, b.T_wc, b.P_pose, b.uv, b.sigma);
    if (!e.ok) {
      rec.reason = "conditioning";
      c->rays.pop_back();
      rec.rays = static_cast<int>(c->rays.size());
      return;
    }
    rec.T = e.T;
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
    // Lines meet behind a camera: no static point in front of the cameras explains them.
    for (const KeptRay& r : c->rays) {
      if (r.d_w.dot(b.p_w - r.T_wc.t) <= 0.0) {
        rec.reason = "behind";
        break;
      }
    }
  }
  rec.threshold = chiSquareQuantile(1.0 - options_.alpha, rec.dof);
  rec.decision_frame = frame;
  if (rec.reason == "behind" || !(rec.T <= rec.threshold)) {
    rec.decision = MotionClass::Moving;
  } else {
    rec.decision = MotionClass::Static;
    rec.reason.clear();
  }
  c->rays.clear();  // decided: the rays are not needed any more
  c->rays.shrink_to_fit();
}

void FeatureClassifier::restart(int id) {
  const auto it = current_.find(id);
  if (it == current_.end()) return;
  closed_.push_back(it->second.rec);
  next_attempt_[id] = it->second.rec.attempt + 1;
  current_.erase(it);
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
