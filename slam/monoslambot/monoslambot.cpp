#include "slam/monoslambot/monoslambot.hpp"

#include <algorithm>
#include <cassert>

namespace slam {

EgoMotion egoMotionFromEstimates(const CameraEstimate& a, const CameraEstimate& b) {
  const double dt = b.t - a.t;
  EgoMotion m = egoMotionBetween(a.T_wc, b.T_wc, dt);
  // Over dt the camera moves by about v dt and turns by omega dt: T = -R_cw v dt and
  // R = Exp(-omega dt) to first order, so only the rates' uncertainty enters.
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = -dt * a.T_wc.R.transpose();
  J.bottomRightCorner<3, 3>() = -dt * Mat3::Identity();
  m.cov = J * a.P_rates * J.transpose();
  return m;
}

MonoSlamBot::MonoSlamBot(const Pinhole& cam, const MonoSlamBotOptions& options, const MonoSlam::InitialCamera& init)
    : cam_(cam), options_(options), slam_(cam, options.slam, init), classifier_(cam, options.classifier), bank_(cam, options.trackers) {
  if (options.correlated_rays) enableCorrelatedRays();
}

void MonoSlamBot::enableCorrelatedRays() {
  classifier_.setPoseProvider([this](const std::vector<int>& kf, std::vector<SE3>* poses, Eigen::MatrixXd* P) {
    slam_.poseClones(kf, poses, P);
  });
}

void MonoSlamBot::process(const Frame& frame, const SE3* known_T_wc) {
  report_ = MonoSlamBotReport{};
  if (slam_.diverged()) return;
  slam_in_.index = moving_in_.index = frame.index;
  slam_in_.t = moving_in_.t = frame.t;
  slam_in_.features.clear();
  moving_in_.features.clear();
  candidates_.clear();
  given_up_.clear();

  // Oracle: a map feature whose object moves now leaves the map for a tracker.
  if (oracle_) {
    for (const FeatureMeasurement& m : frame.features)
      if (slam_.hasFeature(m.id) && oracle_(m.id) && slam_.removeFeature(m.id)) ++report_.to_trackers;
  }
  for (const FeatureMeasurement& m : frame.features) {
    if (slam_.hasFeature(m.id) && !slam_.suspended(m.id)) {
      slam_in_.features.push_back(m);
    } else if (bank_.tracker(m.id)) {
      moving_in_.features.push_back(m);
    } else if (oracle_) {
      (oracle_(m.id) ? moving_in_ : slam_in_).features.push_back(m);
    } else {
      switch (classifier_.decision(m.id)) {
        case MotionClass::Static:
          if (options_.static_decision_frames > 0 && !slam_.retired(m.id) &&
              frame.index - classifier_.record(m.id)->decision_frame > options_.static_decision_frames) {
            classifier_.restart(m.id, "stale");
            candidates_.push_back(&m);
          } else {
            slam_in_.features.push_back(m);
          }
          break;
        case MotionClass::Moving: moving_in_.features.push_back(m); break;
        case MotionClass::Undecided:
          // Pending candidates are classified below; given-up ones are not used, unless a
          // given-up re-test may return to the map.
          if (!classifier_.record(m.id) || classifier_.record(m.id)->pending()) candidates_.push_back(&m);
          else if (restored_.count(m.id)) slam_in_.features.push_back(m);
          else given_up_.push_back(&m);
          break;
      }
    }
  }

  slam_.predict(frame.t);
  slam_.update(slam_in_);
  if (slam_.diverged()) return;
  CameraEstimate c = slam_.camera();
  if (known_T_wc) {
    c.T_wc = *known_T_wc;
    c.P_pose.setZero();
  }
  // Map maintenance: features the map lost are classified again when they come back (the
  // object may have started to move): deleted for failed matches, when the map may start
  // them again, and forgotten out of view. Given-up candidates re-open once parallax has come.
  if (!oracle_) {
    if (options_.slam.reinit_after_frames > 0)
      for (int id : slam_.report().deleted_ids) classifier_.restart(id, "lost");
    for (int id : slam_.report().forgotten_ids) classifier_.restart(id, "reentered");
    for (const FeatureMeasurement* m : given_up_)
      if (classifier_.reopenIfDue(m->id, frame.index, c.T_wc, m->uv)) {
        candidates_.push_back(m);
        ++report_.reopened;
      }
  }

  // Keyframes for correlated rays: a pose clone each keyframe_baseline of camera travel
  // (only while there is something to classify); the oldest unused one goes first.
  assert(!(options_.correlated_rays && known_T_wc) && "a known camera has no pose clones: set correlated_rays false");
  const bool correlated = options_.correlated_rays && !oracle_;
  int keyframe = -1;
  if (correlated && !candidates_.empty() &&
      (keyframes_.empty() || (c.T_wc.t - last_keyframe_position_).norm() >= options_.keyframe_baseline)) {
    while (static_cast<int>(keyframes_.size()) >= options_.max_keyframes) {
      auto victim = keyframes_.begin();
      for (auto it = keyframes_.begin(); it != keyframes_.end(); ++it)
        if (!classifier_.keyframeInUse(*it)) { victim = it; break; }
      classifier_.dropKeyframe(*victim);
      slam_.removePoseClone(*victim);
      keyframes_.erase(victim);
    }
    keyframe = slam_.addPoseClone();
    keyframes_.push_back(keyframe);
    last_keyframe_position_ = c.T_wc.t;
    report_.keyframe = true;
  }
  // Candidates, on the updated camera. A decision counts from this frame on.
  for (const FeatureMeasurement* m : candidates_) {
    const ClassificationRecord& rec =
        classifier_.observe(m->id, frame.index, c.T_wc, c.P_pose, m->uv, m->sigma, correlated ? keyframe : -1);
    if (rec.decision_frame != frame.index) continue;
    const bool suspended = slam_.suspended(m->id);  // a map feature being re-tested
    if (suspended) suspended_since_.erase(m->id);
    if (rec.decision == MotionClass::Moving) {
      ++report_.decided_moving;
      if (suspended) slam_.removeFeature(m->id);
      moving_in_.features.push_back(*m);
    } else if (rec.decision == MotionClass::Static) {
      ++report_.decided_static;
      if (suspended) slam_.resume(m->id);
    } else {
      ++report_.given_up;
      if (suspended) {
        if (options_.restore_undecided_retests) slam_.resume(m->id);
        else slam_.removeFeature(m->id);
      } else if (rec.attempt > 0 && options_.restore_undecided_retests) {
        restored_.insert(m->id);
      }
    }
  }
  // Map features whose innovations stay inconsistent: suspended (or out of the map), classified again.
  if (!oracle_ && options_.retest_inconsistent) {
    for (int id : slam_.report().inconsistent) {
      if (options_.suspend_retested ? slam_.suspend(id) : slam_.removeFeature(id)) {
        if (options_.suspend_retested) suspended_since_[id] = frame.index;
        classifier_.restart(id);
        ++report_.retested;
      }
    }
  }
  // Suspended too long (a re-test that stalls, out of view): out of the map.
  for (auto it = suspended_since_.begin(); it != suspended_since_.end();) {
    if (frame.index - it->second >= options_.max_suspended_frames) {
      slam_.removeFeature(it->first);
      it = suspended_since_.erase(it);
    } else {
      ++it;
    }
  }
  // Trackers ride on the camera: the ego-motion since the previous frame, then the update.
  ego_ = EgoMotion{};
  const bool clones = !known_T_wc && options_.ego_motion_covariance == MonoSlamBotOptions::EgoMotionCovariance::PoseClones;
  if (last_) {
    if (known_T_wc) {
      ego_ = egoMotionBetween(last_->T_wc, c.T_wc, c.t - last_->t);
    } else if (clones && ego_clone_ >= 0) {
      // The previous frame's pose as the map filter knows it now (its clone, refined by this
      // frame's update), the current pose, and the joint covariance of their errors.
      const int now = slam_.addPoseClone();
      std::vector<SE3> poses;
      Eigen::MatrixXd P;
      slam_.poseClones({ego_clone_, now}, &poses, &P);
      slam_.removePoseClone(now);
      Mat6 J_a, J_b;
      ego_ = egoMotionBetween(poses[0], poses[1], c.t - last_->t, &J_a, &J_b);
      Eigen::Matrix<double, 6, 12> J;
      J << J_a, J_b;
      ego_.cov = J * P * J.transpose();
      ego_.cov = 0.5 * (ego_.cov + ego_.cov.transpose()).eval();
    } else if (!clones) {
      ego_ = egoMotionFromEstimates(*last_, c);
    }
    // (PoseClones without a previous clone: no tracker existed in the previous frame, so
    // there is nothing to move.)
    if (ego_.dt > 0.0) bank_.predict(ego_);
  }
  std::sort(moving_in_.features.begin(), moving_in_.features.end(),
            [](const FeatureMeasurement& a, const FeatureMeasurement& b) { return a.id < b.id; });
  bank_.update(moving_in_, c.T_wc);
  // PoseClones: this frame's pose stays cloned while there are trackers to move at the next frame.
  if (ego_clone_ >= 0) slam_.removePoseClone(ego_clone_), ego_clone_ = -1;
  if (clones && bank_.size() > 0) ego_clone_ = slam_.addPoseClone();
  last_ = c;
  pose_ = c.T_wc;
  pose_cov_ = c.P_pose;
  report_.candidates = classifier_.pendingCount();
}

bool MonoSlamBot::discarded(int id) const {
  if (slam_.hasFeature(id) || bank_.tracker(id)) return false;
  if (slam_.retired(id) || bank_.retired(id)) return true;
  const ClassificationRecord* rec = classifier_.record(id);
  return rec && !rec->pending() && rec->decision == MotionClass::Undecided && !restored_.count(id) &&
         !classifier_.reopens();
}

}  // namespace slam
