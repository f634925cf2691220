#include "slam/detection/object_tracker.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <stdexcept>

#include "slam/detection/assignment.hpp"

namespace slam::detection {

ObjectTracker::ObjectTracker(const TrackerOptions& options) : options_(options) {
  if (!(options_.frame_dt > 0.0) || !(options_.measurement_sd > 0.0) || !(options_.accel_sd >= 0.0) ||
      !(options_.initial_speed_sd > 0.0) || !(options_.gate_chi2 > 0.0) || options_.min_hits < 1 ||
      options_.max_misses < 0)
    throw std::invalid_argument(
        "TrackerOptions: expected frame_dt, measurement_sd, initial_speed_sd, gate_chi2 > 0, accel_sd >= 0, "
        "min_hits >= 1, max_misses >= 0");
}

Eigen::Matrix4d ObjectTracker::transition(double dt) {
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = F(1, 3) = dt;
  return F;
}

Eigen::Matrix4d ObjectTracker::processNoise(double dt) const {
  // Continuous white-noise acceleration of spectral density q per axis, integrated over dt.
  const double q = options_.accel_sd * options_.accel_sd;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  for (int a = 0; a < 2; ++a) {
    Q(a, a) = q * dt * dt * dt / 3.0;
    Q(a, a + 2) = Q(a + 2, a) = q * dt * dt / 2.0;
    Q(a + 2, a + 2) = q * dt;
  }
  return Q;
}

std::vector<Track> ObjectTracker::reported() const {
  std::vector<Track> out;
  for (const Track& t : tracks_)
    if (t.confirmed && t.updated) out.push_back(t);
  return out;
}

std::vector<int> ObjectTracker::step(const std::vector<Box>& detections) {
  const double dt = options_.frame_dt;
  const Eigen::Matrix4d F = transition(dt), Q = processNoise(dt);
  const double r = options_.measurement_sd * options_.measurement_sd;
  for (Track& t : tracks_) {
    t.x = F * t.x;
    t.P = F * t.P * F.transpose() + Q;
    t.P = 0.5 * (t.P + t.P.transpose());
    ++t.age;
    t.updated = false;
  }

  // Squared Mahalanobis distance of every detection to every track, through the Cholesky factor of S.
  const int nt = static_cast<int>(tracks_.size()), nd = static_cast<int>(detections.size());
  std::vector<double> cost(static_cast<std::size_t>(nt) * nd, 0.0);
  std::vector<bool> allowed(cost.size(), false);
  std::vector<Eigen::LLT<Eigen::Matrix2d>> S_llt;
  for (int i = 0; i < nt; ++i) {
    const Eigen::Matrix2d S = tracks_[i].P.topLeftCorner<2, 2>() + r * Eigen::Matrix2d::Identity();
    S_llt.emplace_back(S);
    for (int j = 0; j < nd; ++j) {
      const Eigen::Vector2d nu(detections[j].cx() - tracks_[i].x(0), detections[j].cy() - tracks_[i].x(1));
      const double d2 = nu.dot(S_llt.back().solve(nu));
      cost[static_cast<std::size_t>(i) * nd + j] = d2;
      allowed[static_cast<std::size_t>(i) * nd + j] = d2 < options_.gate_chi2;
    }
  }
  const std::vector<int> match = assignMinCost(cost, nt, nd, allowed);

  std::vector<int> owner(nd, 0);
  for (int i = 0; i < nt; ++i) {
    Track& t = tracks_[i];
    const int j = match[i];
    if (j < 0) {
      ++t.misses;
      t.hits = 0;
      continue;
    }
    // Kalman update with H = [I 0]: K = P H^T S^-1, P <- P - K S K^T (symmetric by construction).
    const Eigen::Vector2d nu(detections[j].cx() - t.x(0), detections[j].cy() - t.x(1));
    const Eigen::Matrix<double, 4, 2> PHt = t.P.leftCols<2>();
    const Eigen::Matrix<double, 4, 2> K = S_llt[i].solve(PHt.transpose()).transpose();
    t.x += K * nu;
    t.P -= K * PHt.transpose();
    t.P = 0.5 * (t.P + t.P.transpose());
    const double a = options_.size_smoothing;
    t.w = (1.0 - a) * t.w + a * detections[j].w;
    t.h = (1.0 - a) * t.h + a * detections[j].h;
    ++t.hits;
    t.misses = 0;
    t.updated = true;
    if (t.hits >= options_.min_hits) t.confirmed = true;
    owner[j] = t.id;
  }
  // Deaths: a tentative track at its first miss, a confirmed one after max_misses.
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 return t.misses > 0 && (!t.confirmed || t.misses > options_.max_misses);
                               }),
                tracks_.end());
  // Births.
  const double s0 = options_.initial_speed_sd * options_.initial_speed_sd;
  for (int j = 0; j < nd; ++j) {
    if (owner[j] != 0) continue;
    Track t;
    t.id = next_id_++;
    t.x << detections[j].cx(), detections[j].cy(), 0.0, 0.0;
    t.P = Eigen::Vector4d(r, r, s0, s0).asDiagonal();
    t.w = detections[j].w;
    t.h = detections[j].h;
    t.hits = 1;
    t.updated = true;
    t.confirmed = options_.min_hits <= 1;
    owner[j] = t.id;
    tracks_.push_back(t);
  }
  return owner;
}

}  // namespace slam::detection
