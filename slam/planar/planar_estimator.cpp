#include "slam/planar/planar_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <variant>

#include "slam/planar/bicycle_motion.hpp"
#include "slam/planar/robocentric_ekf_slam.hpp"

namespace slam {

struct PlanarSlamEstimator::Filter {
  std::variant<PlanarEkfSlam, RobocentricEkfSlam, FastSlam> f;

  template <class F>
  decltype(auto) visit(F&& fn) {
    return std::visit(std::forward<F>(fn), f);
  }
  template <class F>
  decltype(auto) visit(F&& fn) const {
    return std::visit(std::forward<F>(fn), f);
  }
};

namespace {

const char* filterName(const PlanarEstimatorOptions& o) {
  switch (o.filter) {
    case PlanarEstimatorOptions::Filter::Ekf: return linearisationName(o.linearisation);
    case PlanarEstimatorOptions::Filter::Robocentric: return "robocentric_ekf";
    case PlanarEstimatorOptions::Filter::FastSlam: return "fastslam";
  }
  return "?";
}

void validate(const PlanarEstimatorOptions& o) {
  auto fail = [](const std::string& field, const std::string& expected) {
    throw std::invalid_argument("PlanarEstimatorOptions." + field + ": expected " + expected);
  };
  if (!(o.wheelbase > 0.0)) fail("wheelbase", "> 0 m");
  if (!(o.sigma_speed > 0.0)) fail("sigma_speed", "> 0 m/s");
  if (o.vehicle == PlanarEstimatorOptions::Vehicle::Unicycle && !(o.sigma_turn_rate > 0.0))
    fail("sigma_turn_rate", "> 0 rad/s");
  if (o.vehicle == PlanarEstimatorOptions::Vehicle::Bicycle && !(o.sigma_steer > 0.0)) fail("sigma_steer", "> 0 rad");
  if (!o.initial_pose.allFinite()) fail("initial_pose", "finite values");
  if (o.association.method != AssociationMethod::Known &&
      (o.filter != PlanarEstimatorOptions::Filter::Ekf || o.linearisation == Linearisation::Ideal))
    fail("association", "'known' for this filter (nearest-neighbour and JCBB association are built for the "
                        "EKF-SLAM filters ekf_slam, fej_ekf and oc_ekf)");
}

}  // namespace

PlanarSlamEstimator::PlanarSlamEstimator(const PlanarEstimatorOptions& options, Rng rng, PlanarTruthHook truth)
    : options_(options), name_(filterName(options)), truth_(std::move(truth)) {
  validate(options_);
  PlanarEkfOptions eo;
  eo.linearisation = options_.linearisation;
  eo.initial_pose = options_.initial_pose;
  eo.initial_covariance = options_.initial_covariance;
  eo.sigma_range = options_.sigma_range;
  eo.sigma_bearing = options_.sigma_bearing;
  const bool ideal = options_.filter == PlanarEstimatorOptions::Filter::Ekf && options_.linearisation == Linearisation::Ideal;
  if (ideal && (!truth_.pose || !truth_.landmarks))
    throw std::invalid_argument("PlanarSlamEstimator: the ideal EKF needs the truth hook (pose and landmarks)");
  bool ok = true;
  const PlanarTruth t0 = truthAt(0.0, &ok);
  if (ideal && !ok) throw std::invalid_argument("PlanarSlamEstimator: the truth hook has no pose at t = 0");
  switch (options_.filter) {
    case PlanarEstimatorOptions::Filter::Ekf:
      filter_ = std::make_unique<Filter>(Filter{PlanarEkfSlam(eo, ideal ? &t0 : nullptr)});
      break;
    case PlanarEstimatorOptions::Filter::Robocentric:
      filter_ = std::make_unique<Filter>(Filter{RobocentricEkfSlam(eo)});
      break;
    case PlanarEstimatorOptions::Filter::FastSlam: {
      FastSlamOptions fo = options_.fastslam;
      fo.initial_pose = options_.initial_pose;
      fo.initial_covariance = options_.initial_covariance;
      fo.sigma_range = options_.sigma_range;
      fo.sigma_bearing = options_.sigma_bearing;
      filter_ = std::make_unique<Filter>(Filter{FastSlam(fo, std::move(rng))});
      break;
    }
  }
}

PlanarSlamEstimator::~PlanarSlamEstimator() = default;

PlanarTruth PlanarSlamEstimator::truthAt(double t, bool* ok) const {
  PlanarTruth truth;
  *ok = false;
  if (!truth_.pose) return truth;
  *ok = truth_.pose(t, &truth.robot);
  truth.landmarks = truth_.landmarks;
  return truth;
}

void PlanarSlamEstimator::propagateTo(double t) {
  if (!(t > t_)) return;
  const double dt = t - t_;
  t_ = t;
  if (!have_u_ || !divergence_.empty()) return;  // at rest until the first odometry sample
  Mat32 J_d_u;
  Vec3 d;
  double s_turn;
  if (options_.vehicle == PlanarEstimatorOptions::Vehicle::Unicycle) {
    d = unicycleIncrement(u_(0), u_(1), dt, &J_d_u);
    s_turn = options_.sigma_turn_rate;
  } else {
    d = bicycleIncrement(u_(0), u_(1), dt, options_.wheelbase, &J_d_u);
    s_turn = options_.sigma_steer;
  }
  Mat3 Q = J_d_u * Vec2(options_.sigma_speed * options_.sigma_speed, s_turn * s_turn).asDiagonal() * J_d_u.transpose();
  if (options_.vehicle == PlanarEstimatorOptions::Vehicle::Bicycle && options_.unbiased_increment) {
    const double f = std::exp(0.5 * options_.sigma_steer * options_.sigma_steer);
    d *= f;
    Q *= f * f;
  }
  bool ok = true;
  const PlanarTruth truth = truthAt(t, &ok);
  filter_->visit([&](auto& f) { f.propagate(d, Q, ok ? &truth : nullptr); });
  if (window_) {
    if (const auto* ekf = std::get_if<PlanarEkfSlam>(&filter_->f)) window_->addPropagation(ekf->lastPropagationJacobian());
    if (const auto* rc = std::get_if<RobocentricEkfSlam>(&filter_->f))
      window_->addPropagation(rc->lastWorldTransition(), rc->lastLandmarkTransition());
  }
  if (!filter_->visit([](const auto& f) { return f.pose().allFinite(); })) divergence_ = "non-finite pose after a propagation";
}

void PlanarSlamEstimator::advance(double t) {
  ScopedTimer timer(&seconds_);
  propagateTo(t);
}

bool PlanarSlamEstimator::process(const SensorEvent& event) {
  ScopedTimer timer(&seconds_);
  const bool unicycle = options_.vehicle == PlanarEstimatorOptions::Vehicle::Unicycle;
  if (const auto* bv = std::get_if<BodyVelocity>(&event.data)) {
    if (!unicycle) return false;
    propagateTo(bv->t);
    u_ = Vec2(bv->v_b.x(), bv->w_b.z());
    have_u_ = true;
    return true;
  }
  if (const auto* ss = std::get_if<SpeedSteer>(&event.data)) {
    if (unicycle) return false;
    propagateTo(ss->t);
    u_ = Vec2(ss->speed, ss->steer);
    have_u_ = true;
    return true;
  }
  const auto* scan = std::get_if<RangeBearingScan>(&event.data);
  if (!scan) return false;
  propagateTo(scan->t);
  report_ = EstimatorFrameReport{};
  if (!divergence_.empty()) return true;
  std::vector<RangeBearingObservation> z;
  z.reserve(scan->returns.size());
  if (options_.association.method == AssociationMethod::Known) {
    for (const RangeBearing& r : scan->returns) {
      if (r.id < 0) continue;  // known association: a return without an id is not used
      z.push_back(RangeBearingObservation{r.id, Vec2(r.range, r.bearing)});
    }
  } else {
    associateScan(*scan, &z);
  }
  const int before = static_cast<int>(filter_->visit([](const auto& f) { return f.landmarkIds().size(); }));
  bool ok = true;
  const PlanarTruth truth = truthAt(scan->t, &ok);
  report_.measured = static_cast<int>(scan->returns.size());
  if (auto* ekf = std::get_if<PlanarEkfSlam>(&filter_->f)) {
    const UpdateReport u = ekf->observe(z, ok ? &truth : nullptr);
    report_.matched = u.accepted;
    report_.nis = u.nis_dof > 0 ? u.nis : 0.0;
    report_.nis_dof = u.nis_dof;
    if (!u.ok) divergence_ = "innovation covariance not positive definite";
    recordObservability(scan->t, ekf->landmarkIds(), ekf->lastMeasurementJacobians());
  } else if (auto* rc = std::get_if<RobocentricEkfSlam>(&filter_->f)) {
    const UpdateReport u = rc->observe(z, nullptr);
    report_.matched = u.accepted;
    report_.nis = u.nis_dof > 0 ? u.nis : 0.0;
    report_.nis_dof = u.nis_dof;
    if (!u.ok) divergence_ = "innovation covariance not positive definite";
    recordObservability(scan->t, rc->landmarkIds(), rc->lastMeasurementJacobians());
  } else {
    const FastSlamUpdateReport u = std::get<FastSlam>(filter_->f).observe(z, nullptr);
    report_.matched = u.updated;
  }
  report_.landmarks = static_cast<int>(filter_->visit([](const auto& f) { return f.landmarkIds().size(); }));
  report_.added = report_.landmarks - before;
  if (divergence_.empty() && !filter_->visit([](const auto& f) { return f.pose().allFinite(); }))
    divergence_ = "non-finite pose after an update";
  return true;
}

std::optional<PlanarPoseEstimate> PlanarSlamEstimator::planarPose() const {
  PlanarPoseEstimate p;
  p.t = t_;
  p.x = filter_->visit([](const auto& f) { return Vec3(f.pose()); });
  p.P = filter_->visit([](const auto& f) { return Mat3(f.poseCovariance()); });
  return p;
}

std::vector<PlanarLandmarkEstimate> PlanarSlamEstimator::planarLandmarks() const {
  return filter_->visit([](const auto& f) {
    std::vector<PlanarLandmarkEstimate> out;
    out.reserve(f.landmarkIds().size());
    for (int id : f.landmarkIds()) out.push_back(PlanarLandmarkEstimate{id, f.landmark(id), f.landmarkCovariance(id)});
    return out;
  });
}

std::optional<CameraEstimate> PlanarSlamEstimator::camera() const {
  // The robot's body frame (x forward, y left, z up) at z = 0 as a 3D pose, for the trajectory
  // files; its covariance in [dp ; dtheta] with x, y and the rotation about z from the planar
  // one (z, roll and pitch are exact). Scored through planarPose(), not this.
  const PlanarPoseEstimate p = *planarPose();
  CameraEstimate c;
  c.t = p.t;
  c.T_wc.R = Eigen::AngleAxisd(p.x(2), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  c.T_wc.t = Eigen::Vector3d(p.x(0), p.x(1), 0.0);
  const int idx[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.P_pose(idx[i], idx[j]) = p.P(i, j);
  return c;
}

std::vector<LandmarkEstimate> PlanarSlamEstimator::landmarks() const {
  std::vector<LandmarkEstimate> out;
  for (const PlanarLandmarkEstimate& l : planarLandmarks()) {
    LandmarkEstimate e;
    e.id = l.id;
    e.kind = LandmarkKind::Xyz;
    e.euclidean = true;
    e.converged = true;
    e.p_w = Eigen::Vector3d(l.p.x(), l.p.y(), 0.0);
    e.P_p.setZero();
    e.P_p.topLeftCorner<2, 2>() = l.P;
    out.push_back(e);
  }
  return out;
}

EstimatorHealth PlanarSlamEstimator::health() const {
  EstimatorHealth h;
  h.diverged = !divergence_.empty();
  h.reason = divergence_;
  return h;
}

void PlanarSlamEstimator::restartObservability() { window_restart_ = true; }

void PlanarSlamEstimator::recordObservability(double t, const std::vector<int>& landmark_ids,
                                              const std::vector<PlanarMeasurementJacobian>& H) {
  if ((!window_ || window_restart_) && options_.observability_from >= 0.0 && t >= options_.observability_from) {
    window_ = std::make_unique<PlanarObservabilityWindow>(landmark_ids);
    window_restart_ = false;
  }
  if (window_) window_->addMeasurements(H);
}

void PlanarSlamEstimator::associateScan(const RangeBearingScan& scan, std::vector<RangeBearingObservation>* z) {
  // Only the measured range and bearing go into the association; the true ids are read
  // afterwards, to count what it did.
  auto& ekf = std::get<PlanarEkfSlam>(filter_->f);
  AssociationCounts& c = association_;
  const AssociationOptions& ao = options_.association;
  // Tentative landmarks whose confirmation window has passed without enough pairings go
  // (in name order: deterministic).
  std::vector<int> expired;
  for (const auto& [name, t] : tentative_)
    if (c.scans - t.first_scan >= ao.confirm_scans - 1) expired.push_back(name);  // c.scans: the scans before this one
  std::sort(expired.begin(), expired.end());
  for (int name : expired) {
    ekf.removeLandmark(name);
    ++c.removed;
    if (origin_.at(name) < 0) ++c.removed_clutter;
    origin_.erase(name);
    tentative_.erase(name);
  }
  std::vector<Vec2> zs;
  zs.reserve(scan.returns.size());
  for (const RangeBearing& r : scan.returns) zs.emplace_back(r.range, r.bearing);
  std::vector<Vec2> z_hat;
  Eigen::MatrixXd C;
  ekf.predictAll(&z_hat, &C);
  const AssociationResult a = associate(zs, ekf.measurementNoise(), z_hat, C, options_.association);
  const std::vector<int> names = ekf.landmarkIds();
  c.valid = true;
  ++c.scans;
  c.nodes += a.nodes;
  c.node_limited += a.node_limit ? 1 : 0;
  for (std::size_t k = 0; k < zs.size(); ++k) {
    const int truth_id = scan.returns[k].id;
    const bool clutter = truth_id < 0;
    ++c.returns;
    c.clutter += clutter;
    const int pick = a.landmark[k];
    if (pick >= 0) {
      const int name = names[static_cast<std::size_t>(pick)];
      ++c.paired;
      if (clutter) ++c.clutter_paired;
      else if (origin_.at(name) == truth_id) ++c.correct;
      else ++c.wrong;
      const auto t = tentative_.find(name);
      if (t != tentative_.end() && ++t->second.hits >= ao.confirm_hits) tentative_.erase(t);
      z->push_back(RangeBearingObservation{name, zs[k]});
    } else if (pick == AssociationResult::kNew) {
      bool pole_mapped = false;
      for (const auto& [n, o] : origin_) pole_mapped = pole_mapped || (!clutter && o == truth_id);
      const int name = (!clutter && !origin_.count(truth_id)) ? truth_id : next_name_++;
      origin_[name] = clutter ? -1 : truth_id;
      if (ao.confirm_hits > 1) tentative_[name] = Tentative{c.scans, 1};
      ++c.new_landmarks;
      if (clutter) ++c.new_clutter;
      else if (pole_mapped) ++c.new_duplicates;
      z->push_back(RangeBearingObservation{name, zs[k]});
    } else {
      ++c.dropped;
      c.dropped_clutter += clutter;
    }
  }
}

}  // namespace slam
