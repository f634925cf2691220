#include "slam/monoslam/monoslam.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "slam/geometry/quaternion.hpp"
#include "slam/landmarks/anchored_inverse_scaling.hpp"
#include "slam/landmarks/inverse_depth.hpp"
#include "slam/util/chi_square.hpp"

namespace slam {

namespace {
constexpr int kCameraKind = -1;
constexpr int kCloneKind = -2;
int kindTag(LandmarkKind k) { return static_cast<int>(k); }
}  // namespace

MonoSlam::MonoSlam(const Pinhole& camera, const MonoSlamOptions& options, const InitialCamera& init)
    : cam_(camera), options_(options), state_(13 + 4 * options.max_landmarks + 8), t_(init.t0), innovation_health_(options.health),
      ransac_rng_(options.ransac_seed), candidates_(options.particle) {
  init_counts_.valid = true;
  Vec13 x;
  x.segment<3>(CameraStateIndex::r) = init.T_wc.t;
  x.segment<4>(CameraStateIndex::q) = rotationToQuat(init.T_wc.R);
  x.segment<3>(CameraStateIndex::v) = init.v_w;
  x.segment<3>(CameraStateIndex::w) = init.omega_c;
  Mat13 P = Mat13::Zero();
  P.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() * init.sigma_position * init.sigma_position;
  // Orientation sd about the camera axes, mapped to the quaternion: dq = 1/2 q (x) (0, dtheta).
  Eigen::Matrix<double, 4, 3> J_q_theta;
  const Eigen::Vector4d q = x.segment<4>(CameraStateIndex::q);
  Eigen::Matrix4d J_qq_b;
  quatMultiply(q, Eigen::Vector4d(1, 0, 0, 0), nullptr, &J_qq_b);
  J_q_theta = 0.5 * J_qq_b.rightCols<3>();
  P.block<4, 4>(3, 3) = J_q_theta * J_q_theta.transpose() * init.sigma_orientation * init.sigma_orientation;
  P.block<3, 3>(7, 7) = Eigen::Matrix3d::Identity() * init.sigma_velocity * init.sigma_velocity;
  P.block<3, 3>(10, 10) = Eigen::Matrix3d::Identity() * init.sigma_angular_velocity * init.sigma_angular_velocity;
  camera_block_ = state_.addBlock(kCameraKind, x, P);
}

void MonoSlam::addKnownLandmark(int id, const Eigen::Vector3d& p_w, const Eigen::Matrix3d& P) {
  MapFeature f;
  f.block = state_.addBlock(kindTag(LandmarkKind::Xyz), p_w, P);
  f.kind = LandmarkKind::Xyz;
  f.known = true;
  features_[id] = f;
}

CameraPoseQ MonoSlam::cameraPoseQ() const {
  const auto xc = state_.segment(camera_block_);
  CameraPoseQ T;
  T.r_wc = xc.segment<3>(CameraStateIndex::r);
  T.q_wc = xc.segment<4>(CameraStateIndex::q);
  return T;
}

void MonoSlam::predict(double t) {
  if (diverged()) return;
  const double dt = t - t_;
  if (dt <= 0.0) return;
  Mat13 F;
  Eigen::Matrix<double, 13, 6> G;
  const Vec13 x = state_.segment(camera_block_);
  const Vec13 xn = predictConstantVelocity(x, dt, &F, &G);
  const Eigen::Matrix<double, 6, 6> Qn = impulseCovariance(options_.process, dt);
  state_.propagateBlock(camera_block_, xn, F, G * Qn * G.transpose());
  t_ = t;
}

void MonoSlam::normaliseQuaternion() {
  Vec13 x = state_.segment(camera_block_);
  Eigen::Matrix4d J_qn;
  x.segment<4>(CameraStateIndex::q) = quatNormalize(x.segment<4>(CameraStateIndex::q), &J_qn);
  Mat13 J = Mat13::Identity();
  J.block<4, 4>(CameraStateIndex::q, CameraStateIndex::q) = J_qn;
  state_.transformBlock(camera_block_, x, J, kCameraKind);
}

bool MonoSlam::checkHealthy(int frame) {
  const bool full = options_.full_psd_check_every > 0 && frame % options_.full_psd_check_every == 0;
  const HealthReport h = checkHealth(state_, full);
  if (h.ok()) return true;
  divergence_ = std::string("frame ") + std::to_string(frame) + ": " + h.problem();
  return false;
}

void MonoSlam::update(const Frame& frame) {
  report_ = FrameReport{};
  report_.frame = frame.index;
  frame_index_ = frame.index;
  report_.init = init_counts_;
  ++frames_;
  if (diverged()) return;

  const CameraPoseQ T = cameraPoseQ();
  std::map<int, const FeatureMeasurement*> by_id;
  for (const FeatureMeasurement& m : frame.features) by_id[m.id] = &m;

  // Predict every feature; measurements of the visible ones.
  std::vector<Measurement> z;
  std::vector<int> z_ids;
  std::vector<const FeatureMeasurement*> z_meas;
  std::vector<Eigen::Vector2d> z_white;  // whitened innovations for the consistency watch
  std::vector<Eigen::Vector2d> occupied;
  for (auto& [id, f] : features_) {
    if (f.suspended) continue;
    LandmarkPrediction pr;
    const LandmarkModel& model = landmarkModel(f.kind);
    if (!model.predict(cam_, T, state_.segment(f.block), &pr)) continue;
    if (!inImage(cam_, pr.uv, options_.image_margin_px)) continue;
    ++f.predicted;
    f.last_visible = frame.index;
    ++report_.predicted_visible;
    occupied.push_back(pr.uv);
    const auto it = by_id.find(id);
    if (it == by_id.end()) continue;
    ++report_.measured;
    Measurement m;
    m.innovation = it->second->uv - pr.uv;
    m.R = Eigen::Matrix2d::Identity() * it->second->sigma * it->second->sigma;
    m.H = {{camera_block_, 0, pr.J_uv_cam}, {f.block, 0, pr.J_uv_x}};
    m.tag = id;
    if (options_.consistency_window > 0 && !f.known) {
      const Eigen::LLT<Eigen::Matrix2d> llt(innovationCovariance(f, pr, it->second->sigma));
      z_white.push_back(llt.info() == Eigen::Success ? Eigen::Vector2d(llt.matrixL().solve(m.innovation))
                                                     : Eigen::Vector2d::Constant(NAN));
    } else {
      z_white.push_back(Eigen::Vector2d::Zero());
    }
    z.push_back(std::move(m));
    z_ids.push_back(id);
    z_meas.push_back(it->second);
  }

  UpdateOptions uo;
  uo.gate_by_dof = {0.0, 0.0, chiSquare2Quantile(options_.gate_probability)};
  const UpdateReport ur = options_.update_method == MonoSlamOptions::UpdateMethod::OnePointRansac
                               ? updateOnePointRansac(z, z_ids, z_meas, uo)
                               : ekfUpdate(state_, z, uo);
  if (!ur.ok) {
    divergence_ = "frame " + std::to_string(frame.index) + ": innovation covariance not positive definite";
    return;
  }
  report_.matched = ur.accepted;
  report_.gated = ur.gated;
  report_.nis = ur.nis;
  report_.nis_dof = ur.nis_dof;
  innovation_health_.addFrame(frame.index, ur.nis, ur.nis_dof, report_.measured, report_.gated);
  for (std::size_t i = 0; i < z_ids.size(); ++i) {
    if (!ur.accepted_flags[i]) {
      report_.rejected.push_back(z_ids[i]);
      continue;
    }
    MapFeature& f = features_[z_ids[i]];
    ++f.matched;
    report_.fused.push_back(z_ids[i]);
    if (!f.updated && !f.known) {
      f.updated = true;
      ++init_counts_.first_updates;
      init_counts_.first_update_frames += frame.index - f.first_seen;
    }
  }
  if (options_.consistency_window > 0) {
    const std::size_t w = static_cast<std::size_t>(options_.consistency_window);
    const bool mean = options_.consistency_statistic == MonoSlamOptions::ConsistencyStatistic::MeanInnovation;
    const double limit = chiSquareQuantile(options_.consistency_probability, mean ? 2 : 2 * options_.consistency_window);
    for (std::size_t i = 0; i < z_ids.size(); ++i) {
      MapFeature& f = features_[z_ids[i]];
      if (f.known) continue;
      f.recent_z.push_back(z_white[i]);
      if (f.recent_z.size() > w) f.recent_z.erase(f.recent_z.begin());
      if (f.recent_z.size() < w) continue;
      Eigen::Vector2d sum = Eigen::Vector2d::Zero();
      double sum_sq = 0.0;
      for (const Eigen::Vector2d& zk : f.recent_z) sum += zk, sum_sq += zk.squaredNorm();
      const double T = mean ? sum.squaredNorm() / static_cast<double>(w) : sum_sq;
      if (!(T <= limit)) report_.inconsistent.push_back(z_ids[i]);
    }
  }
  normaliseQuaternion();
  if (!checkHealthy(frame.index)) return;

  switchLinearFeatures();
  const std::size_t occupied_by_features = occupied.size();
  if (options_.particle_depth_init) updateCandidates(frame.index, by_id, &occupied);
  const int visible_candidates = static_cast<int>(occupied.size() - occupied_by_features);

  // Delete features that keep failing to match (Davison 2007: fewer than half of the
  // predicted matches after a trial period). Known-target points stay.
  for (auto it = features_.begin(); it != features_.end();) {
    const MapFeature& f = it->second;
    if (!f.known && !f.suspended && f.predicted >= options_.judge_after &&
        f.matched < options_.min_match_ratio * f.predicted) {
      state_.removeBlock(f.block);
      if (!f.updated) ++init_counts_.lost_in_init;
      retired_[it->first] = frame.index;
      report_.deleted_ids.push_back(it->first);
      it = features_.erase(it);
      ++report_.deleted;
    } else {
      ++it;
    }
  }

  // The target number of visible features: map features predicted in the image that are
  // still in the map, and the candidates in the image.
  int short_of_target = 0;
  if (options_.target_visible > 0) {
    int visible = visible_candidates;
    for (const auto& [id, f] : features_) visible += !f.suspended && f.last_visible == frame.index ? 1 : 0;
    short_of_target = std::max(0, options_.target_visible - visible);
  }
  if (report_.matched < options_.min_matched || short_of_target > 0) {
    // Matched measurements also occupy their cells.
    for (std::size_t i = 0; i < z_ids.size(); ++i)
      if (ur.accepted_flags[i]) occupied.push_back(by_id[z_ids[i]]->uv);
    initialiseFeatures(frame, occupied, short_of_target);
  }
  std::sort(report_.deleted_ids.begin(), report_.deleted_ids.end());
  std::sort(report_.forgotten_ids.begin(), report_.forgotten_ids.end());
  report_.landmarks = static_cast<int>(features_.size());
  report_.candidates = candidates_.size();
  report_.init = init_counts_;
  checkHealthy(frame.index);
}

void MonoSlam::updateCandidates(int frame, const std::map<int, const FeatureMeasurement*>& by_id,
                                std::vector<Eigen::Vector2d>* occupied) {
  const ParticleCandidates::Outcome o =
      candidates_.update(state_, camera_block_, cam_, cameraPoseQ(), by_id, chiSquare2Quantile(options_.gate_probability),
                         options_.image_margin_px, kindTag(LandmarkKind::Xyz));
  for (const ParticleCandidates::Converted& c : o.converted) {
    MapFeature f;
    f.block = c.block;
    f.kind = LandmarkKind::Xyz;
    f.first_frame = frame;
    f.first_seen = c.first_frame;
    f.last_visible = frame;
    features_[c.id] = f;
  }
  init_counts_.converted += static_cast<int>(o.converted.size());
  init_counts_.given_up += static_cast<int>(o.given_up.size());
  init_counts_.lost_in_init += static_cast<int>(o.given_up.size());
  for (int id : o.given_up) retired_[id] = frame, report_.deleted_ids.push_back(id);
  occupied->insert(occupied->end(), o.occupied.begin(), o.occupied.end());
}

std::vector<MeasurementPrediction> MonoSlam::predictMeasurements(double pixel_sigma) const {
  std::vector<MeasurementPrediction> out;
  if (diverged()) return out;
  const CameraPoseQ T = cameraPoseQ();
  for (const auto& [id, f] : features_) {
    if (f.suspended) continue;  // tracked like a candidate while it is classified again
    LandmarkPrediction pr;
    if (!landmarkModel(f.kind).predict(cam_, T, state_.segment(f.block), &pr)) continue;
    if (!inImage(cam_, pr.uv, options_.image_margin_px)) continue;
    MeasurementPrediction m;
    m.id = id;
    m.uv = pr.uv;
    m.S = innovationCovariance(f, pr, pixel_sigma);
    out.push_back(m);
  }
  return out;
}

Eigen::Matrix2d MonoSlam::innovationCovariance(const MapFeature& f, const LandmarkPrediction& pr, double sigma) const {
  const auto P = state_.P();
  const int c = state_.block(camera_block_).offset;  // (r, q) are the first 7 components
  const StateBlock& b = state_.block(f.block);
  // S = Jc Pcc Jc^T + Jc Pcf Jf^T + (Jc Pcf Jf^T)^T + Jf Pff Jf^T + sigma^2 I.
  const Eigen::Matrix2d cross = pr.J_uv_cam * P.block(c, b.offset, 7, b.size) * pr.J_uv_x.transpose();
  Eigen::Matrix2d S = pr.J_uv_cam * P.block<7, 7>(c, c) * pr.J_uv_cam.transpose() + cross + cross.transpose() +
                      pr.J_uv_x * P.block(b.offset, b.offset, b.size, b.size) * pr.J_uv_x.transpose() +
                      Eigen::Matrix2d::Identity() * sigma * sigma;
  return 0.5 * (S + S.transpose());
}

bool MonoSlam::suspend(int id) {
  const auto it = features_.find(id);
  if (it == features_.end() || it->second.known) return false;
  it->second.suspended = true;
  return true;
}

bool MonoSlam::resume(int id) {
  const auto it = features_.find(id);
  if (it == features_.end() || !it->second.suspended) return false;
  it->second.suspended = false;
  it->second.recent_z.clear();
  return true;
}

bool MonoSlam::suspended(int id) const {
  const auto it = features_.find(id);
  return it != features_.end() && it->second.suspended;
}

bool MonoSlam::removeFeature(int id) {
  const auto it = features_.find(id);
  if (it == features_.end() || it->second.known) return false;
  state_.removeBlock(it->second.block);
  features_.erase(it);
  report_.landmarks = static_cast<int>(features_.size());
  return true;
}

int MonoSlam::addPoseClone() {
  const Vec13 x = state_.segment(camera_block_);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(7, 13);
  J.leftCols<7>().setIdentity();
  const BlockId b = state_.addBlockFrom(kCloneKind, x.head<7>(), {{camera_block_, 0, J}}, Eigen::MatrixXd::Zero(7, 7));
  clones_[next_clone_] = b;
  return next_clone_++;
}

void MonoSlam::removePoseClone(int handle) {
  const auto it = clones_.find(handle);
  if (it == clones_.end()) return;
  state_.removeBlock(it->second);
  clones_.erase(it);
}

void MonoSlam::poseClones(const std::vector<int>& handles, std::vector<SE3>* poses, Eigen::MatrixXd* P) const {
  const int m = static_cast<int>(handles.size());
  poses->clear();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6 * m, 7 * m);
  std::vector<const StateBlock*> blocks;
  for (int i = 0; i < m; ++i) {
    const BlockId b = clones_.at(handles[static_cast<std::size_t>(i)]);
    blocks.push_back(&state_.block(b));
    const auto x = state_.segment(b);
    Vec13 full = Vec13::Zero();
    full.head<7>() = x;
    poses->push_back(cameraPose(full));
    J.block<6, 7>(6 * i, 7 * i) = poseErrorJacobian(x.segment<4>(CameraStateIndex::q));
  }
  Eigen::MatrixXd Pc(7 * m, 7 * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      Pc.block<7, 7>(7 * i, 7 * j) = state_.P().block<7, 7>(blocks[static_cast<std::size_t>(i)]->offset, blocks[static_cast<std::size_t>(j)]->offset);
  *P = J * Pc * J.transpose();
  *P = 0.5 * (*P + P->transpose()).eval();
}

void MonoSlam::switchLinearFeatures() {
  // Civera's linearity index decides both conversions: inverse depth -> XYZ, anchored
  // inverse scaling -> the world form (docs/landmarks.md, sections 3.4 and 5.3).
  const Eigen::Vector3d r_wc = state_.segment(camera_block_).segment<3>(CameraStateIndex::r);
  for (auto& [id, f] : features_) {
    if (f.kind != LandmarkKind::InverseDepth && f.kind != LandmarkKind::AnchoredInverseScaling) continue;
    const StateBlock& b = state_.block(f.block);
    const bool id_point = f.kind == LandmarkKind::InverseDepth;
    const int scale = id_point ? 5 : 6;  // rho or w
    const double sigma = std::sqrt(std::max(state_.P()(b.offset + scale, b.offset + scale), 0.0));
    const auto x = state_.segment(f.block);
    const double index = id_point ? inverseDepthLinearityIndex(x, sigma, r_wc) : anchoredLinearityIndex(x, sigma, r_wc);
    if (!(index < options_.linearity_threshold)) continue;
    if (id_point) {
      Eigen::Matrix<double, 3, 6> J;
      const Eigen::Vector3d p = inverseDepthToXyz(x, &J);
      state_.transformBlock(f.block, p, J, kindTag(LandmarkKind::Xyz));
      f.kind = LandmarkKind::Xyz;
    } else {
      Eigen::Matrix<double, 4, 7> J;
      const Eigen::Vector4d y = anchoredToInverseScaling(x, &J);
      state_.transformBlock(f.block, y, J, kindTag(LandmarkKind::InverseScaling));
      f.kind = LandmarkKind::InverseScaling;
    }
    ++report_.switched;
  }
}

bool MonoSlam::retired(int id) const {
  const auto it = retired_.find(id);
  if (it == retired_.end()) return false;
  return options_.reinit_after_frames <= 0 || frame_index_ - it->second < options_.reinit_after_frames;
}

bool MonoSlam::makeRoom(int frame) {
  if (static_cast<int>(features_.size()) + candidates_.size() < options_.max_landmarks) return true;
  if (options_.forget_after_frames <= 0) return false;
  // The feature out of view the longest (the lowest id among equals: deterministic).
  auto victim = features_.end();
  for (auto it = features_.begin(); it != features_.end(); ++it) {
    const MapFeature& f = it->second;
    if (f.known || f.suspended || frame - f.last_visible < options_.forget_after_frames) continue;
    if (victim == features_.end() || f.last_visible < victim->second.last_visible) victim = it;
  }
  if (victim == features_.end()) return false;
  state_.removeBlock(victim->second.block);
  report_.forgotten_ids.push_back(victim->first);
  ++report_.forgotten;
  features_.erase(victim);
  return true;
}

void MonoSlam::initialiseFeatures(const Frame& frame, const std::vector<Eigen::Vector2d>& occupied, int beyond_grid) {
  const int cols = options_.grid_cols, rows = options_.grid_rows;
  auto cellOf = [&](const Eigen::Vector2d& uv) {
    const int c = std::clamp(static_cast<int>((uv.x() + 0.5) / cam_.width * cols), 0, cols - 1);
    const int r = std::clamp(static_cast<int>((uv.y() + 0.5) / cam_.height * rows), 0, rows - 1);
    return r * cols + c;
  };
  std::vector<bool> taken(static_cast<std::size_t>(cols * rows), false);
  for (const Eigen::Vector2d& uv : occupied)
    if (inImage(cam_, uv)) taken[static_cast<std::size_t>(cellOf(uv))] = true;
  // One candidate per free cell: the unmapped measurement nearest the cell's centre (a
  // deterministic choice that spreads features over the image).
  std::vector<const FeatureMeasurement*> pick(taken.size(), nullptr);
  std::vector<double> best(taken.size(), INFINITY);
  std::vector<const FeatureMeasurement*> eligible;
  for (const FeatureMeasurement& m : frame.features) {
    if (features_.count(m.id) || retired(m.id) || candidates_.has(m.id)) continue;
    if (!inImage(cam_, m.uv, options_.image_margin_px)) continue;
    eligible.push_back(&m);
    const int cell = cellOf(m.uv);
    if (taken[static_cast<std::size_t>(cell)]) continue;
    const Eigen::Vector2d centre(((cell % cols) + 0.5) * cam_.width / cols - 0.5,
                                 ((cell / cols) + 0.5) * cam_.height / rows - 0.5);
    const double d = (m.uv - centre).squaredNorm();
    if (d < best[static_cast<std::size_t>(cell)]) best[static_cast<std::size_t>(cell)] = d, pick[static_cast<std::size_t>(cell)] = &m;
  }
  std::vector<const FeatureMeasurement*> order;
  for (const FeatureMeasurement* m : pick)
    if (m) order.push_back(m);
  // Beyond the free cells (the target number of visible features): greedy farthest-point
  // choice, each new feature the measurement whose distance to the nearest visible feature,
  // matched measurement or feature already chosen is largest (the first in the frame's order
  // among equals).
  const int more = std::min(beyond_grid - static_cast<int>(order.size()), options_.max_new_per_frame - static_cast<int>(order.size()));
  if (more > 0) {
    std::vector<Eigen::Vector2d> seeds;
    for (const Eigen::Vector2d& uv : occupied)
      if (inImage(cam_, uv)) seeds.push_back(uv);
    for (const FeatureMeasurement* m : order) seeds.push_back(m->uv);
    std::vector<double> nearest(eligible.size(), INFINITY);
    std::vector<bool> chosen(eligible.size(), false);
    for (std::size_t i = 0; i < eligible.size(); ++i) {
      if (std::find(order.begin(), order.end(), eligible[i]) != order.end()) chosen[i] = true;
      for (const Eigen::Vector2d& uv : seeds) nearest[i] = std::min(nearest[i], (eligible[i]->uv - uv).squaredNorm());
    }
    for (int k = 0; k < more; ++k) {
      std::size_t arg = eligible.size();
      for (std::size_t i = 0; i < eligible.size(); ++i)
        if (!chosen[i] && (arg == eligible.size() || nearest[i] > nearest[arg])) arg = i;
      if (arg == eligible.size()) break;
      chosen[arg] = true;
      order.push_back(eligible[arg]);
      for (std::size_t i = 0; i < eligible.size(); ++i)
        nearest[i] = std::min(nearest[i], (eligible[i]->uv - eligible[arg]->uv).squaredNorm());
    }
  }
  const LandmarkKind kind = options_.landmark == LandmarkKind::InverseScaling && options_.anchor_inverse_scaling
                                ? LandmarkKind::AnchoredInverseScaling
                                : options_.landmark;
  const LandmarkModel& model = landmarkModel(kind);
  const CameraPoseQ T = cameraPoseQ();
  int added = 0;
  for (const FeatureMeasurement* m : order) {
    if (added >= options_.max_new_per_frame || !makeRoom(frame.index)) break;
    ++init_counts_.started;
    ++added;
    if (options_.particle_depth_init) {
      candidates_.add(state_, camera_block_, cam_, T, m->id, m->uv, m->sigma, frame.index);
      continue;
    }
    const LandmarkInit init = model.initialize(cam_, T, m->uv, m->sigma, options_.prior);
    MapFeature f;
    f.kind = kind;
    f.first_frame = frame.index;
    f.first_seen = frame.index;
    f.last_visible = frame.index;
    f.block = state_.addBlockFrom(kindTag(f.kind), init.x, {{camera_block_, 0, init.J_x_cam}},
                                  init.J_x_noise * init.noise_cov * init.J_x_noise.transpose());
    features_[m->id] = f;
  }
  report_.added = added;
}

void MonoSlam::restartCamera(double t, const Vec13& x, const Mat13& P) {
  const StateBlock& b = state_.block(camera_block_);
  state_.segment(camera_block_) = x;
  auto Pm = state_.P();
  Pm.middleRows(b.offset, b.size).setZero();
  Pm.middleCols(b.offset, b.size).setZero();
  Pm.block(b.offset, b.offset, b.size, b.size) = 0.5 * (P + P.transpose());
  t_ = t;
}

BlockId MonoSlam::featureBlock(int id) const {
  const auto it = features_.find(id);
  return it == features_.end() ? -1 : it->second.block;
}

CameraEstimate MonoSlam::camera() const {
  CameraEstimate c;
  c.t = t_;
  const Vec13 x = state_.segment(camera_block_);
  c.T_wc = cameraPose(x);
  const Eigen::Matrix<double, 6, 7> J = poseErrorJacobian(x.segment<4>(CameraStateIndex::q));
  const StateBlock& b = state_.block(camera_block_);
  c.P_pose = J * state_.P().block(b.offset, b.offset, 7, 7) * J.transpose();
  c.P_pose = 0.5 * (c.P_pose + c.P_pose.transpose()).eval();
  c.v_w = x.segment<3>(CameraStateIndex::v);
  c.omega_c = x.segment<3>(CameraStateIndex::w);
  c.P_rates = state_.P().block(b.offset + CameraStateIndex::v, b.offset + CameraStateIndex::v, 6, 6);
  c.P_rates = 0.5 * (c.P_rates + c.P_rates.transpose()).eval();
  return c;
}

std::vector<LandmarkEstimate> MonoSlam::landmarks() const {
  std::vector<LandmarkEstimate> out;
  const Eigen::Vector3d r_wc = state_.segment(camera_block_).segment<3>(CameraStateIndex::r);
  for (const auto& [id, f] : features_) {
    if (f.suspended) continue;
    LandmarkEstimate e;
    e.id = id;
    e.kind = f.kind;
    e.known = f.known;
    e.first_frame = f.first_frame;
    const StateBlock& b = state_.block(f.block);
    Eigen::MatrixXd J;
    if (landmarkModel(f.kind).toEuclidean(state_.segment(f.block), &e.p_w, &J)) {
      e.euclidean = true;
      e.P_p = J * state_.P().block(b.offset, b.offset, b.size, b.size) * J.transpose();
      e.P_p = 0.5 * (e.P_p + e.P_p.transpose()).eval();
      const double sd = std::sqrt(std::max(e.P_p.eigenvalues().real().maxCoeff(), 0.0));
      e.converged = e.P_p.allFinite() && sd < options_.converged_ratio * (e.p_w - r_wc).norm();
    }
    out.push_back(e);
  }
  return out;
}

}  // namespace slam
