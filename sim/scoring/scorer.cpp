#include "sim/scoring/scorer.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "sim/scoring/consistency.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/planar/planar_motion.hpp"

namespace sim {

Scorer::Scorer(const TruthSource& truth, int watch_feature) : truth_(truth), watch_(watch_feature) {}

void Scorer::scoreCamera(const slam::Estimator& estimator, const slam::CameraEstimate& c,
                         const slam::EstimatorFrameReport& rep, FrameMetrics* m) const {
  const CameraState& f = truth_.camera();
  const PoseNees pn = poseNees(f.T_wc, c.T_wc, c.P_pose);
  m->nees_pose = pn.pose;
  m->nees_position = pn.position;
  m->nees_orientation = pn.orientation;
  m->error_position = (f.T_wc.t - c.T_wc.t).norm();
  m->error_orientation = slam::so3Log(c.T_wc.R.transpose() * f.T_wc.R).norm();
  m->sd_position = std::sqrt(c.P_pose.topLeftCorner<3, 3>().trace());
  m->sd_orientation = std::sqrt(c.P_pose.bottomRightCorner<3, 3>().trace());
  m->nis = rep.nis_dof > 0 ? rep.nis : NAN;
  m->nis_dof = rep.nis_dof;
  m->predicted_visible = rep.predicted_visible;
  m->measured = rep.measured;
  m->matched = rep.matched;
  m->gated = rep.gated;
  m->landmarks = rep.landmarks;
  m->added = rep.added;
  m->deleted = rep.deleted;
  m->switched = rep.switched;
  // Converged static features (not the known target) against their true positions.
  double se = 0.0;
  for (const slam::LandmarkEstimate& l : estimator.landmarks()) {
    slam::Vec6 y;
    int object = -1;
    if (l.known || !l.converged || !truth_.feature(l.id, &y, &object) || object >= 0) continue;
    const Eigen::Vector3d e = y.head<3>() - l.p_w;
    bool ok = false;
    const double v = nees(e, l.P_p, &ok);
    if (!ok) continue;
    m->landmark_nees_sum += v;
    ++m->landmarks_scored;
    se += e.squaredNorm();
  }
  if (m->landmarks_scored > 0) m->landmark_error_rms = std::sqrt(se / m->landmarks_scored);
}

void Scorer::scoreTrackers(const slam::Estimator& estimator, const slam::EstimatorFrameReport& rep,
                           FrameMetrics* m, TrackerTrace* trace) const {
  m->trackers = rep.trackers;
  m->tracker_created = rep.tracker_created;
  m->tracker_deleted = rep.tracker_deleted;
  m->tracker_updated = rep.tracker_updated;
  m->tracker_gated = rep.tracker_gated;
  double sp = 0.0, sv = 0.0;
  for (const slam::TrackerEstimate& e : estimator.trackers()) {
    slam::Vec6 y;
    const bool watched = e.id == watch_;
    if (watched) trace->tracked = true, trace->x = e.x, trace->finite = e.finite, trace->y = e.y, trace->P = e.P;
    int object = -1;
    TrackerRecord* rec = nullptr;
    if (records_) {
      records_->emplace_back();
      rec = &records_->back();
      rec->frame = m->frame, rec->t = m->t, rec->id = e.id, rec->finite = e.finite;
      if (e.finite) rec->y = e.y, rec->P = e.P;
      if (truth_.feature(e.id, &y, &object)) rec->has_truth = true, rec->truth = y, rec->object = object;
    }
    if (!e.finite || !truth_.feature(e.id, &y, &object)) continue;
    const slam::Vec6 err = y - e.y;
    bool ok = false;
    const double v = nees(err, e.P, &ok);
    if (watched) trace->truth = y, trace->nees = ok ? v : NAN;
    if (!ok) continue;
    if (rec) rec->nees = v;
    m->tracker_nees_sum += v;
    ++m->trackers_scored;
    sp += err.head<3>().squaredNorm();
    sv += err.tail<3>().squaredNorm();
  }
  if (m->trackers_scored > 0) {
    m->tracker_error_position_rms = std::sqrt(sp / m->trackers_scored);
    m->tracker_error_velocity_rms = std::sqrt(sv / m->trackers_scored);
  }
  if (const slam::EgoMotion* ego = estimator.lastEgoMotion()) trace->ego = *ego;
}

void Scorer::scorePlanar(const slam::Estimator& estimator, const slam::PlanarPoseEstimate& p,
                         const slam::EstimatorFrameReport& rep, FrameMetrics* m) const {
  // The plane's NEES convention: e = [p_true - p_est ; wrap(phi_true - phi_est)], 3 dof;
  // position 2 dof, heading 1 dof (docs/planar-slam.md, section 15).
  const slam::SE3& T = truth_.camera().T_wc;
  const double phi_true = std::atan2(T.R(1, 0), T.R(0, 0));
  Eigen::Vector3d e(T.t.x() - p.x(0), T.t.y() - p.x(1), slam::wrapAngle(phi_true - p.x(2)));
  bool ok = false;
  // A numerically singular covariance is not scored: after the first odometry step from a
  // start known exactly, P has rank 2 (the velocity noise spans two of the three directions)
  // and its Cholesky factor may still succeed on rounding, with a NEES of 1e8 or more.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p.P, Eigen::EigenvaluesOnly);
  const bool regular = eig.info() == Eigen::Success && eig.eigenvalues()(0) > kPlanarRankTolerance * eig.eigenvalues()(2);
  m->nees_pose = regular ? nees(e, p.P, &ok) : NAN;
  m->nees_position = regular ? nees(Eigen::VectorXd(e.head<2>()), Eigen::MatrixXd(p.P.topLeftCorner<2, 2>()), &ok) : NAN;
  m->nees_orientation =
      regular ? nees(Eigen::VectorXd(e.tail<1>()), Eigen::MatrixXd(p.P.bottomRightCorner<1, 1>()), &ok) : NAN;
  m->error_position = e.head<2>().norm();
  m->error_orientation = std::abs(e(2));
  m->sd_position = std::sqrt(std::max(p.P.topLeftCorner<2, 2>().trace(), 0.0));
  m->sd_orientation = std::sqrt(std::max(p.P(2, 2), 0.0));
  m->nis = rep.nis_dof > 0 ? rep.nis : NAN;
  m->nis_dof = rep.nis_dof;
  m->measured = rep.measured;
  m->matched = rep.matched;
  m->landmarks = rep.landmarks;
  m->added = rep.added;
  double se = 0.0;
  for (const slam::PlanarLandmarkEstimate& l : estimator.planarLandmarks()) {
    slam::Vec6 y;
    int object = -1;
    if (!truth_.feature(l.id, &y, &object)) continue;
    const Eigen::Vector2d el = y.head<2>() - l.p;
    const double v = nees(el, l.P, &ok);
    if (!ok) continue;
    m->landmark_nees_sum += v;
    ++m->landmarks_scored;
    se += el.squaredNorm();
  }
  if (m->landmarks_scored > 0) m->landmark_error_rms = std::sqrt(se / m->landmarks_scored);
}

std::optional<slam::CameraEstimate> Scorer::scoreFrame(const slam::Estimator& estimator, const slam::Frame& input,
                                                       int frame, FrameMetrics* m, TrackerTrace* trace) {
  const slam::EstimatorFrameReport rep = estimator.frameReport();
  const std::optional<slam::CameraEstimate> camera = estimator.camera();
  if (const auto planar = estimator.planarPose()) scorePlanar(estimator, *planar, rep, m);
  else if (camera) scoreCamera(estimator, *camera, rep, m);
  if (estimator.tracksMovingFeatures()) scoreTrackers(estimator, rep, m, trace);
  m->candidates = rep.candidates;
  m->decided_static = rep.decided_static;
  m->decided_moving = rep.decided_moving;
  m->given_up = rep.given_up;
  m->retested = rep.retested;
  if (!estimator.classifies()) return camera;
  for (const slam::FeatureMeasurement& fm : input.features) {
    const slam::ClassificationRecord* rec = estimator.classification(fm.id);
    if (!rec || !(rec->pending() || rec->decision_frame == frame)) continue;
    ClassifiedFeature& cf = window_truth_[{rec->id, rec->attempt}];
    int object = -1;
    cf.truth_speed = std::max(cf.truth_speed, truth_.speed(fm.id, &object));
    cf.object = object;
    cf.truth_moving = cf.truth_speed > kMovingSpeed;
  }
  return camera;
}

void Scorer::finishTrace(const slam::Frame& measurements, TrackerTrace* trace) const {
  for (const slam::FeatureMeasurement& fm : measurements.features)
    if (fm.id == watch_) trace->measured = true;
  if (!trace->tracked || !trace->finite) {
    int object = -1;
    truth_.feature(watch_, &trace->truth, &object);
  }
}

std::vector<ClassifiedFeature> Scorer::classifications(const slam::Estimator& estimator) const {
  std::vector<ClassifiedFeature> out;
  for (const slam::ClassificationRecord& rec : estimator.classifications()) {
    const auto it = window_truth_.find({rec.id, rec.attempt});
    ClassifiedFeature cf;
    if (it != window_truth_.end()) {
      cf = it->second;
    } else {
      cf.truth_speed = truth_.speed(rec.id, &cf.object);
      cf.truth_moving = cf.truth_speed > kMovingSpeed;
    }
    cf.rec = rec;
    out.push_back(cf);
  }
  return out;
}

}  // namespace sim
