#include "slam/localmaps/local_maps_estimator.hpp"

#include <Eigen/Dense>
#include <cstdint>
#include <limits>

#include "slam/geometry/quaternion.hpp"
#include "slam/localmaps/local_map_summary.hpp"

namespace slam {

namespace {

// The 13-state covariance of a camera whose pose covariance is P_pose (pose perturbation) and
// rates covariance P_rates, uncorrelated: dr = dp, dq = 1/2 q (x) (0, dtheta).
Mat13 cameraCovariance(const Eigen::Vector4d& q, const Mat6& P_pose, const Mat6& P_rates) {
  Eigen::Matrix4d J_qq_b;
  quatMultiply(q, Eigen::Vector4d(1, 0, 0, 0), nullptr, &J_qq_b);
  Eigen::Matrix<double, 7, 6> J = Eigen::Matrix<double, 7, 6>::Zero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.bottomRightCorner<4, 3>() = 0.5 * J_qq_b.rightCols<3>();
  Mat13 P = Mat13::Zero();
  P.topLeftCorner<7, 7>() = J * P_pose * J.transpose();
  P.bottomRightCorner<6, 6>() = P_rates;
  return 0.5 * (P + P.transpose());
}

// Rates [v ; omega] of a camera whose map frame turns by R_new_old: v is in the map frame,
// omega in the camera's (unchanged).
// a += b, counter by counter.
void addCounts(FeatureInitCounts* a, const FeatureInitCounts& b) {
  a->valid = a->valid || b.valid;
  a->started += b.started;
  a->lost_in_init += b.lost_in_init;
  a->given_up += b.given_up;
  a->converted += b.converted;
  a->first_updates += b.first_updates;
  a->first_update_frames += b.first_update_frames;
}

void rotateRates(const Mat3& R_new_old, Vec13* x, const Mat6& P_rates, Mat6* P_out) {
  x->segment<3>(CameraStateIndex::v) = R_new_old * x->segment<3>(CameraStateIndex::v);
  Mat6 J = Mat6::Identity();
  J.topLeftCorner<3, 3>() = R_new_old;
  *P_out = J * P_rates * J.transpose();
}

}  // namespace

LocalMapsEstimator::LocalMapsEstimator(const Pinhole& cam, const LocalMapsOptions& options,
                                       const MonoSlam::InitialCamera& init)
    : cam_(cam), options_(options), global_(0, init.t0) {
  Map m;
  m.filter = std::make_unique<MonoSlam>(cam_, localOptions(), init);
  m.record.index = 0;
  m.record.base = 0;
  m.start_g = init.T_wc.t;  // B_0 is the world frame; map 0's area is around where the camera started
  maps_.push_back(std::move(m));
}

MonoSlamOptions LocalMapsEstimator::localOptions() const {
  MonoSlamOptions o = options_.filter;
  o.max_landmarks = options_.max_features;
  // Each new map draws its own 1-point RANSAC hypotheses (maps_.size() is the index it gets).
  o.ransac_seed ^= 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(maps_.size());
  return o;
}

void LocalMapsEstimator::addKnownLandmark(int id, const Eigen::Vector3d& p_w, const Eigen::Matrix3d& P) {
  maps_[0].filter->addKnownLandmark(id, p_w, P);
  known_.insert(id);
}

void LocalMapsEstimator::advance(double t) {
  ScopedTimer timer(&seconds_);
  MonoSlam& f = *maps_[static_cast<std::size_t>(current_)].filter;
  if (!f.diverged()) f.predict(t);
}

bool LocalMapsEstimator::process(const SensorEvent& event) {
  const auto* frame = std::get_if<Frame>(&event.data);
  if (!frame) return false;
  ScopedTimer timer(&seconds_);
  MonoSlam& f = *maps_[static_cast<std::size_t>(current_)].filter;
  if (f.diverged()) return true;
  f.predict(frame->t);
  f.update(*frame);
  last_frame_ = frame->index;
  if (!f.diverged()) {
    double spent = 0.0;
    {
      ScopedTimer g(&spent);
      maybeClose(frame->index, frame->t);
    }
    global_seconds_ += spent;
  }
  return true;
}

std::vector<MeasurementPrediction> LocalMapsEstimator::predictMeasurements(double t, double pixel_sigma) {
  ScopedTimer timer(&seconds_);
  MonoSlam& f = *maps_[static_cast<std::size_t>(current_)].filter;
  if (f.diverged()) return {};
  f.predict(t);
  return f.predictMeasurements(pixel_sigma);
}

void LocalMapsEstimator::openMap(int base, int frame, double t, const Vec13& x, const Mat13& P) {
  MonoSlam::InitialCamera ic;
  ic.t0 = t;
  ic.sigma_position = 0.0;
  ic.sigma_orientation = 0.0;
  Map m;
  m.filter = std::make_unique<MonoSlam>(cam_, localOptions(), ic);
  m.filter->restartCamera(t, x, P);
  m.record.index = static_cast<int>(maps_.size());
  m.record.base = base;
  m.record.opened_frame = frame;
  m.start_g = global_.baseFramePose(base).t;
  maps_.push_back(std::move(m));
  current_ = static_cast<int>(maps_.size()) - 1;
}

void LocalMapsEstimator::maybeClose(int frame, double t) {
  Map& cur = maps_[static_cast<std::size_t>(current_)];
  if (cur.filter->report().landmarks < options_.max_features) return;
  const CameraEstimate c = cur.filter->camera();  // in the map's base frame
  const SE3 T_gb = baseOf(current_);
  const Vec3 c_g = act(T_gb, c.T_wc.t);
  const double dist = (c_g - cur.start_g).norm();
  const bool base_frames = options_.method == LocalMapsOptions::Method::BaseFrames;
  // base_frames: a map the camera came back to is kept while the camera is within its area.
  if (base_frames && cur.radius >= 0.0 && dist <= cur.radius) return;

  cur.record.closed_frame = frame;
  Vec13 x = cur.filter->state().segment(cur.filter->cameraBlock());
  if (!base_frames) {
    cur.record.summary = summariseLocalMap(*cur.filter);
    int nb = 0;
    last_join_ = global_.join(cur.record.base, cur.record.summary, frame, t, options_.fuse_gate_probability, &nb);
    addCounts(&released_init_, cur.filter->report().init);  // its features' initialisation stays counted
    cur.filter.reset();  // joined: the global map holds it now
    // The new map starts at the camera: zero pose covariance; the rates turn into its frame.
    const Mat3 R_bc = c.T_wc.R;
    Mat6 P_rates;
    rotateRates(R_bc.transpose(), &x, c.P_rates, &P_rates);
    x.head<3>().setZero();
    x.segment<4>(CameraStateIndex::q) = Eigen::Vector4d(1, 0, 0, 0);
    openMap(nb, frame, t, x, cameraCovariance(x.segment<4>(CameraStateIndex::q), Mat6::Zero(), P_rates));
    return;
  }

  if (cur.radius < 0.0) cur.radius = dist;
  // The closed map whose area the camera is in, nearest base frame first.
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < maps_.size(); ++j) {
    if (static_cast<int>(j) == current_ || maps_[j].radius < 0.0) continue;
    const double d = (c_g - maps_[j].start_g).norm();
    if (d < maps_[j].radius && d < best_d) best = static_cast<int>(j), best_d = d;
  }
  if (best >= 0) {
    // Carry the camera into map `best` through the chain: T_bjc = T_gbj^-1 T_gbi T_bic, with
    // the joint covariance of the two base frames and the camera's in map i.
    Map& next = maps_[static_cast<std::size_t>(best)];
    Mat6 J_j, J_i, J_c;
    const SE3 T_gbj = baseOf(best);
    const SE3 T_bjc = relocateCamera(T_gbj, T_gb, c.T_wc, &J_j, &J_i, &J_c);
    const Eigen::Matrix<double, 12, 12> Pji = global_.jointCovariance(next.record.base, cur.record.base);
    Eigen::Matrix<double, 6, 12> J_ji;
    J_ji << J_j, J_i;
    const Mat6 P_pose = J_ji * Pji * J_ji.transpose() + J_c * c.P_pose * J_c.transpose();
    Mat6 P_rates;
    rotateRates(T_gbj.R.transpose() * T_gb.R, &x, c.P_rates, &P_rates);
    x.head<3>() = T_bjc.t;
    x.segment<4>(CameraStateIndex::q) = rotationToQuat(T_bjc.R);
    next.filter->restartCamera(t, x, cameraCovariance(x.segment<4>(CameraStateIndex::q), P_pose, P_rates));
    next.record.closed_frame = -1;
    ++next.record.reopened;
    current_ = best;
  } else {
    const int nb = global_.addBaseFrame(cur.record.base, c.T_wc, c.P_pose, frame, t);
    Mat6 P_rates;
    rotateRates(c.T_wc.R.transpose(), &x, c.P_rates, &P_rates);
    x.head<3>().setZero();
    x.segment<4>(CameraStateIndex::q) = Eigen::Vector4d(1, 0, 0, 0);
    openMap(nb, frame, t, x, cameraCovariance(x.segment<4>(CameraStateIndex::q), Mat6::Zero(), P_rates));
  }
}

FeatureRole LocalMapsEstimator::role(int id) const {
  if (known_.count(id)) return FeatureRole::KnownTarget;
  return maps_[static_cast<std::size_t>(current_)].filter->hasFeature(id) ? FeatureRole::Mapped : FeatureRole::Unknown;
}

bool LocalMapsEstimator::discarded(int id) const {
  return maps_[static_cast<std::size_t>(current_)].filter->retired(id);
}

std::optional<CameraEstimate> LocalMapsEstimator::camera() const {
  const MonoSlam& f = *maps_[static_cast<std::size_t>(current_)].filter;
  if (f.diverged()) return std::nullopt;
  const CameraEstimate c = f.camera();
  const int base = maps_[static_cast<std::size_t>(current_)].record.base;
  const GlobalBaseFrame b = global_.baseFrame(base);
  CameraEstimate g = c;
  Mat6 J_b, J_c;
  g.T_wc = composeBaseFrame(b.T_gb, c.T_wc, &J_b, &J_c);
  g.P_pose = J_b * b.P * J_b.transpose() + J_c * c.P_pose * J_c.transpose();
  g.P_pose = 0.5 * (g.P_pose + g.P_pose.transpose()).eval();
  g.v_w = b.T_gb.R * c.v_w;
  Mat6 J = Mat6::Identity();
  J.topLeftCorner<3, 3>() = b.T_gb.R;
  g.P_rates = J * c.P_rates * J.transpose();
  return g;
}

std::vector<LandmarkEstimate> LocalMapsEstimator::landmarks() const {
  const Map& cur = maps_[static_cast<std::size_t>(current_)];
  const GlobalBaseFrame b = global_.baseFrame(cur.record.base);
  std::vector<LandmarkEstimate> out = cur.filter->landmarks();
  for (LandmarkEstimate& e : out) {
    if (!e.euclidean) continue;
    Eigen::Matrix<double, 3, 6> J_t;
    Mat3 J_p;
    e.p_w = localToGlobal(b.T_gb, e.p_w, &J_t, &J_p);
    e.P_p = J_t * b.P * J_t.transpose() + J_p * e.P_p * J_p.transpose();
    e.P_p = 0.5 * (e.P_p + e.P_p.transpose()).eval();
  }
  return out;
}

EstimatorFrameReport LocalMapsEstimator::frameReport() const {
  EstimatorFrameReport r;
  addMapReport(maps_[static_cast<std::size_t>(current_)].filter->report(), &r);
  // Feature initialisation is counted over the whole run: every map's, the released ones too
  // (a feature started again in a new map counts again: it is initialised again there).
  r.init = released_init_;
  for (const Map& m : maps_)
    if (m.filter) addCounts(&r.init, m.filter->report().init);
  return r;
}

EstimatorHealth LocalMapsEstimator::health() const {
  const MonoSlam& f = *maps_[static_cast<std::size_t>(current_)].filter;
  EstimatorHealth h;
  h.diverged = f.diverged();
  h.reason = f.divergence();
  if (h.diverged) h.reason = "local map " + std::to_string(current_) + ": " + h.reason;
  h.innovation = f.innovationHealth();
  return h;
}

std::vector<LocalMapRecord> LocalMapsEstimator::localMaps() const {
  std::vector<LocalMapRecord> out;
  for (const Map& m : maps_) {
    LocalMapRecord r = m.record;
    if (m.filter) r.summary = summariseLocalMap(*m.filter);
    out.push_back(r);
  }
  return out;
}

GlobalMapEstimate LocalMapsEstimator::globalMapEstimate() const {
  GlobalMapEstimate g;
  const Map& cur = maps_[static_cast<std::size_t>(current_)];
  if (options_.method == LocalMapsOptions::Method::Joined) {
    // The open map joined into a copy: its features too, and the camera now as the last base
    // frame (unless the map was opened at this very frame: nothing to add).
    if (cur.record.opened_frame == last_frame_ && maps_.size() > 1) {
      g.base_frames = global_.baseFrames();
      g.features = global_.features();
      return g;
    }
    GlobalMap copy = global_;
    int nb = 0;
    copy.join(cur.record.base, summariseLocalMap(*cur.filter), last_frame_, cur.filter->camera().t,
              options_.fuse_gate_probability, &nb);
    g.base_frames = copy.baseFrames();
    g.features = copy.features();
    return g;
  }
  g.base_frames = global_.baseFrames();
  for (const Map& m : maps_) {
    const LocalMapSummary s = summariseLocalMap(*m.filter);
    const GlobalBaseFrame b = global_.baseFrame(m.record.base);
    for (std::size_t i = 0; i < s.ids.size(); ++i) {
      Eigen::Matrix<double, 3, 6> J_t;
      Mat3 J_p;
      GlobalFeature f;
      f.id = s.ids[i];
      f.map = m.record.index;
      f.known = s.known[i];
      f.p_g = localToGlobal(b.T_gb, s.p_b[i], &J_t, &J_p);
      const Mat3 Pp = s.P.block<3, 3>(6 + 3 * static_cast<int>(i), 6 + 3 * static_cast<int>(i));
      f.P = J_t * b.P * J_t.transpose() + J_p * Pp * J_p.transpose();
      f.P = 0.5 * (f.P + f.P.transpose()).eval();
      g.features.push_back(f);
    }
  }
  return g;
}

}  // namespace slam
