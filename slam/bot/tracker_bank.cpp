// The bank of bearing-only trackers: life cycle of one tracker per moving feature id and the
// world-frame estimates with the camera pose's uncertainty. Rules: docs/bot.md, section 10.
#include "slam/bot/tracker_bank.hpp"

#include <algorithm>
#include <cassert>

namespace slam {

TrackerBank::TrackerBank(const Pinhole& cam, const TrackerBankOptions& options) : cam_(cam), options_(options) {
  assert(options.max_trackers >= 0 && options.delete_after_misses >= 1);
}

void TrackerBank::predict(const EgoMotion& m) {
  for (auto& [id, e] : trackers_) e.tracker.predict(m);
}

void TrackerBank::update(const Frame& moving, const SE3& T_wc) {
  pose_ = T_wc;
  update(moving);
}

void TrackerBank::update(const Frame& moving) {
  TrackerBankReport rep;
  auto isRetired = [this](int id) { return std::binary_search(retired_.begin(), retired_.end(), id); };
  auto retire = [this](int id) { retired_.insert(std::lower_bound(retired_.begin(), retired_.end(), id), id); };
  // First measurement of each id in this frame (a frame lists an id once; extra copies are
  // ignored rather than fused twice).
  std::map<int, const FeatureMeasurement*> by_id;
  for (const FeatureMeasurement& f : moving.features) by_id.emplace(f.id, &f);

  for (auto it = trackers_.begin(); it != trackers_.end();) {
    Entry& e = it->second;
    ++e.age;
    bool hit = false;
    const auto z = by_id.find(it->first);
    if (z != by_id.end()) {
      const BearingOnlyTracker::UpdateResult r = e.tracker.update(z->second->uv, z->second->sigma);
      if (!r.in_front) {
        ++rep.behind;
      } else if (r.accepted) {
        ++rep.updated;
        rep.nis_sum += r.chi2;
        hit = true;
      } else if (r.ok) {
        ++rep.gated;
      }
    }
    e.misses = hit ? 0 : e.misses + 1;
    // A tracker whose covariance went bad is a numerical failure of that tracker only: it is
    // dropped like a lost one, not allowed to poison the estimates.
    if (e.misses >= options_.delete_after_misses || !e.tracker.healthy()) {
      retire(it->first);
      ++rep.deleted;
      it = trackers_.erase(it);
    } else {
      ++it;
    }
  }

  for (const auto& [id, f] : by_id) {
    if (trackers_.count(id) != 0 || isRetired(id)) continue;
    // Beyond the cap a new feature is skipped, not retired: it may get a tracker at a later
    // frame once others have been deleted.
    if (size() >= options_.max_trackers) continue;
    BotOptions bot = options_.bot;
    Eigen::Vector3d v0 = Eigen::Vector3d::Zero();
    double w0 = bot.inverse_depth_mean;
    if (prior_means_ && prior_means_(id, pose_, &w0, &v0)) bot.inverse_depth_mean = w0;
    else v0.setZero();
    trackers_.emplace(id, Entry{BearingOnlyTracker(cam_, bot, f->uv, f->sigma, v0), moving.index, 0, 0});
    ++rep.created;
  }
  rep.trackers = size();
  report_ = rep;
}

std::vector<TrackerEstimate> TrackerBank::estimates(const SE3& T_wc, const Mat6* P_pose) const {
  std::vector<TrackerEstimate> out;
  out.reserve(trackers_.size());
  for (const auto& [id, e] : trackers_) {
    TrackerEstimate est;
    est.id = id;
    est.age = e.age;
    est.first_frame = e.first_frame;
    est.x = e.tracker.x();
    Eigen::Matrix<double, 6, 7> J_y_x;
    Mat6 J_y_pose;
    est.finite = botToWorld(e.tracker.x(), T_wc, &est.y, &J_y_x, P_pose ? &J_y_pose : nullptr);
    if (est.finite) {
      // P_y = J_y_x P J_y_x^T (+ J_y_pose P_pose J_y_pose^T, tracker and camera uncorrelated).
      Mat6 P = J_y_x * e.tracker.P() * J_y_x.transpose();
      if (P_pose) P.noalias() += J_y_pose * (*P_pose) * J_y_pose.transpose();
      est.P = 0.5 * (P + P.transpose());
    } else {
      est.y.setZero();
    }
    out.push_back(est);
  }
  return out;
}

const BearingOnlyTracker* TrackerBank::tracker(int id) const {
  const auto it = trackers_.find(id);
  return it == trackers_.end() ? nullptr : &it->second.tracker;
}

bool TrackerBank::retired(int id) const { return std::binary_search(retired_.begin(), retired_.end(), id); }

}  // namespace slam
