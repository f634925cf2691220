// The visual-inertial EKF on SE(3); the equations are in docs/vislam.md, "The estimator".
#include "slam/vislam/vislam_ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "slam/util/chi_square.hpp"

namespace slam {

namespace {

using Mat33 = Eigen::Matrix3d;

// The stereo measurement reduced to the three rows that carry information about the state,
// y = A z = [uL, (vL + vR) / 2, uR]: the model predicts vL = vR, so the fourth independent
// combination vL - vR has a zero Jacobian and noise uncorrelated with y (R = sigma^2 I), and
// dropping it changes neither the correction nor the posterior covariance (docs/vislam.md).
Mat34 reductionA() {
  Mat34 A;
  A << 1, 0, 0, 0,  //
      0, 0.5, 0, 0.5,  //
      0, 0, 1, 0;
  return A;
}

}  // namespace

const char* vislamModeName(VislamMode m) {
  switch (m) {
    case VislamMode::DeadReckoning: return "dead_reckoning";
    case VislamMode::Localize: return "localize";
    case VislamMode::Map: return "map";
    case VislamMode::Slam: return "slam";
  }
  return "?";
}

const char* vislamErrorFormName(VislamErrorForm f) {
  switch (f) {
    case VislamErrorForm::Invariant: return "invariant";
    case VislamErrorForm::Body: return "body";
  }
  return "?";
}

const char* vislamLandmarksName(VislamLandmarks l) {
  switch (l) {
    case VislamLandmarks::Xyz: return "xyz";
    case VislamLandmarks::AnchoredInverseDepth: return "anchored_inverse_depth";
  }
  return "?";
}

const char* vislamTwistIntegrationName(VislamTwistIntegration t) {
  switch (t) {
    case VislamTwistIntegration::Hold: return "hold";
    case VislamTwistIntegration::Trapezoid: return "trapezoid";
  }
  return "?";
}

Mat6 VislamOptions::defaultW() {
  const double delta = 0.1, sv = 0.05, sw = 0.005;
  Vec6 d;
  d << Vec3::Constant(sv * sv * delta), Vec3::Constant(sw * sw * delta);
  return d.asDiagonal();
}

std::string validateVislamOptions(const VislamOptions& o) {
  std::ostringstream os;
  if (!o.W.allFinite() || (o.W - o.W.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + o.W.cwiseAbs().maxCoeff())) {
    os << "W must be a finite symmetric 6x6 matrix";
  } else if (Eigen::SelfAdjointEigenSolver<Mat6>(o.W).eigenvalues().minCoeff() < -1e-15 * (1.0 + o.W.norm())) {
    os << "W must be positive semi-definite";
  } else if (!(o.gate_alpha < 1.0) || std::isnan(o.gate_alpha)) {
    os << "gate_alpha must be < 1 (<= 0: no gate), got " << o.gate_alpha;
  } else if (!(o.max_depth > 0.0)) {
    os << "max_depth must be > 0 [m], got " << o.max_depth;
  } else if (!(o.max_vertical_px >= 0.0)) {
    os << "max_vertical_px must be >= 0 [px], got " << o.max_vertical_px;
  } else if (o.max_landmarks < 0) {
    os << "max_landmarks must be >= 0, got " << o.max_landmarks;
  } else if (o.drop_after_frames < 1) {
    os << "drop_after_frames must be >= 1, got " << o.drop_after_frames;
  } else if (o.grid_cols < 1 || o.grid_rows < 1) {
    os << "grid_cols and grid_rows must be >= 1, got " << o.grid_cols << " x " << o.grid_rows;
  } else if (!(o.converged_ratio > 0.0)) {
    os << "converged_ratio must be > 0, got " << o.converged_ratio;
  } else if (o.full_psd_check_every < 0) {
    os << "full_psd_check_every must be >= 0, got " << o.full_psd_check_every;
  } else if (o.update_iterations < 1 || o.update_iterations > 50) {
    os << "update_iterations must be in [1, 50], got " << o.update_iterations;
  } else if (!(o.iteration_tolerance >= 0.0)) {
    os << "iteration_tolerance must be >= 0, got " << o.iteration_tolerance;
  } else if (o.landmarks == VislamLandmarks::AnchoredInverseDepth && o.error_form != VislamErrorForm::Invariant) {
    os << "landmarks anchored_inverse_depth needs error_form invariant (its anchors' errors are world-frame)";
  }
  return os.str();
}

void VislamRejections::add(const VislamRejections& o) {
  non_positive_disparity += o.non_positive_disparity;
  too_far += o.too_far;
  vertical_mismatch += o.vertical_mismatch;
  behind_camera += o.behind_camera;
  gated += o.gated;
}

struct VislamEkf::Observation {
  int id = -1;
  int slot = -1;  // index in slots_; -1: a known-map landmark (not in the state)
  int anchor = -1;  // index in anchors_ of an anchored landmark; -1: XYZ or known
  Vec4 z;         // the measured [uL vL uR vR]
  double sigma = 1.0;  // its pixel sd
  Vec3 nu;        // reduced innovation A (z - h)
  Mat36 H_T;      // w.r.t. the pose perturbation
  Mat33 H_m;      // w.r.t. the landmark (XYZ, or psi when anchored)
  Mat36 H_A = Mat36::Zero();  // anchored: w.r.t. the anchor's left error
  Mat33 R;        // reduced measurement noise (plus a known landmark's own uncertainty)
  Eigen::Vector2d pixel;  // left pixel, for the new-landmark grid
};

VislamEkf::VislamEkf(const StereoRig& rig, const VislamOptions& options, const InitialPose& init)
    : rig_(rig), options_(options), t_(init.t0), T_wi_(init.T_wi), innovation_health_(options.health) {
  std::string e = validateStereoRig(rig);
  if (!e.empty()) throw std::invalid_argument("stereo rig: " + e);
  e = validateVislamOptions(options);
  if (!e.empty()) throw std::invalid_argument("vislam options: " + e);
  if (!init.P.allFinite()) throw std::invalid_argument("vislam initial pose: covariance must be finite");
  min_disparity_ = rig.fx * rig.b / options.max_depth;
  gate_ = options.gate_alpha > 0.0 ? chiSquareQuantile(1.0 - options.gate_alpha, 3) : 0.0;
  const bool has_map = options.mode == VislamMode::Map || options.mode == VislamMode::Slam;
  const int capacity = 6 + (has_map ? 3 * options.max_landmarks : 0);
  P_ = Eigen::MatrixXd::Zero(capacity, capacity);
  P_.topLeftCorner<6, 6>() = 0.5 * (init.P + init.P.transpose());
  if (invariant()) {
    // T exp(xi^) = exp((Ad(T) xi)^) T: the world-frame error is Ad(T) xi.
    const Mat6 Ad = se3Adjoint(T_wi_);
    const Mat6 PL = Ad * P_.topLeftCorner<6, 6>() * Ad.transpose();
    P_.topLeftCorner<6, 6>() = 0.5 * (PL + PL.transpose());
  }
  if (options.mode == VislamMode::Map) P_.topLeftCorner<6, 6>().setZero();  // poses are given
}

std::string VislamEkf::name() const { return std::string("vislam_") + vislamModeName(options_.mode); }

void VislamEkf::addKnownLandmark(int id, const Vec3& m_w, const Mat3& P) {
  if (options_.mode != VislamMode::Localize) return;
  known_[id] = Known{m_w, 0.5 * (P + P.transpose())};
}

void VislamEkf::advance(double t) {
  ScopedTimer timer(&seconds_);
  predictTo(t);
}

bool VislamEkf::process(const SensorEvent& event) {
  ScopedTimer timer(&seconds_);
  switch (event.kind()) {
    case SensorKind::BodyVelocity: {
      const auto& bv = std::get<BodyVelocity>(event.data);
      Vec6 u;
      u << bv.v_b, bv.w_b;
      if (options_.twist_integration == VislamTwistIntegration::Trapezoid && have_u_)
        predictTo(bv.t, 0.5 * (u_ + u));  // the interval since the last sample (or frame)
      else
        predictTo(bv.t);  // the previous sample holds up to this one
      u_ = u;
      have_u_ = true;
      return true;
    }
    case SensorKind::Stereo:
      processFrame(std::get<StereoFrame>(event.data));
      return true;
    case SensorKind::KnownPose:
      if (options_.mode != VislamMode::Map) return false;
      setKnownPose(std::get<KnownPose>(event.data));
      return true;
    default:
      return false;
  }
}

void VislamEkf::predictTo(double t) { predictTo(t, u_); }

void VislamEkf::predictTo(double t, const Vec6& u) {
  if (diverged() || !(t > t_)) return;
  const double tau = t - t_;
  t_ = t;
  Mat6 F;
  T_wi_ = predictImuPose(T_wi_, u, tau, &F);
  if (options_.mode == VislamMode::Map) return;  // the pose is taken as known: no covariance
  const Mat6 Jr = se3RightJacobian(tau * u);
  auto P = P_.topLeftCorner(n_, n_);
  if (invariant()) {
    // exp(xi^) T exp(tau u^) exp((tau Jr du)^) = exp((xi + Ad(T') tau Jr du)^) T': F = I, the
    // noise enters through Ad(T'); the landmark errors do not move.
    const Mat6 G = se3Adjoint(T_wi_) * Jr;
    Q_pending_ += tau * G * options_.W * G.transpose();
    return;
  }
  const Mat6 Pxx = P.topLeftCorner<6, 6>();
  Mat6 Pn = F * Pxx * F.transpose() + tau * Jr * options_.W * Jr.transpose();
  P.topLeftCorner<6, 6>() = 0.5 * (Pn + Pn.transpose());
  F_since_frame_ = F * F_since_frame_;
  if (n_ > 6) {
    P.topRightCorner(6, n_ - 6) = F * P.topRightCorner(6, n_ - 6);
    P.bottomLeftCorner(n_ - 6, 6) = P.topRightCorner(6, n_ - 6).transpose();
  }
}

void VislamEkf::setKnownPose(const KnownPose& kp) {
  predictTo(kp.t);
  if (diverged()) return;
  T_wi_ = options_.known_pose_frame == KnownPoseFrame::Camera ? compose(kp.T_wc, inverse(rig_.T_imu_cam)) : kp.T_wc;
}

void VislamEkf::processFrame(const StereoFrame& frame) {
  predictTo(frame.t);
  report_ = VislamFrameReport{};
  report_.frame = frames_;
  report_.measured = static_cast<int>(frame.features.size());
  lin_ = VislamLinearisation{};
  lin_.F = F_since_frame_;
  anchor_of_frame_ = -1;
  flushNoise();
  F_since_frame_.setIdentity();
  const int k_frame = frames_++;
  if (diverged()) return;
  if (options_.mode == VislamMode::DeadReckoning) {
    report_.landmarks = 0;
    checkHealthy(k_frame);
    innovation_health_.addFrame(k_frame, 0.0, 0, 0, 0);
    return;
  }
  const bool maps = options_.mode == VislamMode::Map || options_.mode == VislamMode::Slam;
  std::vector<Observation> obs;
  std::vector<int> candidates;  // indices in frame.features
  std::vector<Eigen::Vector2d> occupied;  // left pixels of measured landmarks in the state
  std::set<int> seen;
  VislamRejections& rej = report_.rejected;
  int measured_known = 0;
  for (std::size_t i = 0; i < frame.features.size(); ++i) {
    const StereoFeature& f = frame.features[i];
    if (!seen.insert(f.id).second) continue;  // a repeated id: the first one counts
    const double d = f.z(0) - f.z(2);
    if (!(d > 0.0)) {
      ++rej.non_positive_disparity;
      continue;
    }
    if (d < min_disparity_) {
      ++rej.too_far;
      continue;
    }
    if (!(std::abs(f.z(1) - f.z(3)) <= options_.max_vertical_px)) {
      ++rej.vertical_mismatch;
      continue;
    }
    const auto slot_it = slot_of_.find(f.id);
    const auto known_it = known_.find(f.id);
    if (slot_it == slot_of_.end() && known_it == known_.end()) {
      if (maps) candidates.push_back(static_cast<int>(i));
      continue;
    }
    ++measured_known;
    Observation o;
    o.id = f.id;
    o.pixel = f.z.head<2>();
    occupied.push_back(o.pixel);
    o.slot = slot_it != slot_of_.end() ? slot_it->second : -1;
    const Slot* slot = o.slot >= 0 ? &slots_[static_cast<std::size_t>(o.slot)] : nullptr;
    o.anchor = slot ? slot->anchor : -1;
    const Vec3 m_w = slot ? slot->m_w : known_it->second.m_w;
    const SE3 T_wa = o.anchor >= 0 ? anchors_[static_cast<std::size_t>(o.anchor)].T_wa : SE3{};
    const double depth = o.anchor >= 0 ? anchoredCameraRay(rig_, T_wi_, T_wa, slot->psi).z() : cameraPoint(rig_, T_wi_, m_w).z();
    if (!(depth > 1e-9)) {
      ++rej.behind_camera;
      continue;
    }
    o.z = f.z;
    o.sigma = f.sigma;
    linearise(o, T_wi_, m_w, T_wa, slot ? slot->psi : Vec3::Zero());
    const Mat33 S = innovationCovariance(o);
    Eigen::LLT<Mat33> llt(0.5 * (S + S.transpose()));
    const double chi2 = llt.info() == Eigen::Success ? o.nu.dot(llt.solve(o.nu)) : INFINITY;
    if (gate_ > 0.0 && !(chi2 <= gate_)) {
      ++rej.gated;
      continue;
    }
    obs.push_back(o);
  }
  fuse(obs);
  for (const Observation& o : obs) lin_.rows.push_back({o.id, o.slot >= 0, o.H_T, o.H_m, o.anchor >= 0, o.H_A});
  if (!diverged()) {
    for (const Observation& o : obs)
      if (o.slot >= 0) slots_[o.slot].last_fused = k_frame;
    report_.matched = static_cast<int>(obs.size());
    dropStale(k_frame);
    if (maps) addLandmarks(frame, candidates, occupied);
    report_.landmarks = static_cast<int>(slots_.size());
    checkHealthy(k_frame);
  }
  rejected_total_.add(rej);
  innovation_health_.addFrame(k_frame, report_.nis, report_.nis_dof, measured_known, rej.gated);
}

void VislamEkf::linearise(Observation& o, const SE3& T, const Vec3& m_w, const SE3& T_wa, const Vec3& psi) const {
  const Mat34 A = reductionA();
  const bool pose_estimated = options_.mode != VislamMode::Map;
  const double s2 = o.sigma * o.sigma;
  if (o.anchor >= 0) {
    Mat46 J_z_T, J_z_A;
    Mat43 J_z_psi;
    const Vec4 h = stereoProjectAnchored(rig_, T, T_wa, psi, &J_z_T, &J_z_A, &J_z_psi);
    o.nu = A * (o.z - h);
    o.H_m = A * J_z_psi;
    // Map mode: poses (and so anchors) are given, without error.
    o.H_A = pose_estimated ? Mat36(A * J_z_A) : Mat36::Zero();
    o.H_T = pose_estimated ? Mat36(A * J_z_T) : Mat36::Zero();
    o.R = Vec3(s2, 0.5 * s2, s2).asDiagonal();
    return;
  }
  Mat46 J_z_T;
  Mat43 J_z_m;
  const bool fej = !invariant() && options_.first_estimate_jacobians && o.slot >= 0 &&
                   cameraPoint(rig_, T, slots_[static_cast<std::size_t>(o.slot)].m_first).z() > 1e-9;
  const Vec4 h = stereoProject(rig_, T, m_w, fej ? nullptr : &J_z_T, fej ? nullptr : &J_z_m);
  if (fej) stereoProject(rig_, T, slots_[static_cast<std::size_t>(o.slot)].m_first, &J_z_T, &J_z_m);
  o.nu = A * (o.z - h);
  o.H_m = A * J_z_m;
  if (!pose_estimated) {
    o.H_T.setZero();
  } else if (!invariant()) {
    o.H_T = A * J_z_T;
  } else if (o.slot >= 0) {
    // q_i = R^T (m - p): with p_true = Exp(phi) p + rho and m_true = Exp(phi) m + dm (first
    // order) the rotation cancels, q_i_true = q_i + R^T (dm - rho): H_T = [-H_m, 0].
    o.H_T << -o.H_m, Mat33::Zero();
  } else {
    // A known landmark does not move with the error: the right-perturbation Jacobian of the
    // world-frame error, xi_right = Ad(T^-1) xi.
    o.H_T = A * J_z_T * se3Adjoint(inverse(T));
  }
  o.R = Vec3(s2, 0.5 * s2, s2).asDiagonal();
  if (o.slot < 0) o.R += o.H_m * known_.at(o.id).P * o.H_m.transpose();
}

Mat3 VislamEkf::innovationCovariance(const Observation& o) const {
  // The blocks this measurement touches: pose, its anchor (if any), its landmark (if in the state).
  struct Piece {
    int off, size;
    Eigen::Matrix<double, 3, 6> H;
  };
  Piece pieces[3];
  int n = 0;
  pieces[n++] = Piece{0, 6, o.H_T};
  if (o.anchor >= 0) pieces[n++] = Piece{anchors_[static_cast<std::size_t>(o.anchor)].off, 6, o.H_A};
  if (o.slot >= 0) {
    Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
    H.leftCols<3>() = o.H_m;
    pieces[n++] = Piece{offsetOf(o.slot), 3, H};
  }
  Mat3 S = o.R;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      S.noalias() += pieces[a].H.leftCols(pieces[a].size) *
                     P_.block(pieces[a].off, pieces[b].off, pieces[a].size, pieces[b].size) *
                     pieces[b].H.leftCols(pieces[b].size).transpose();
  return S;
}

SE3 VislamEkf::correctedPose(const Eigen::VectorXd& dx) const {
  if (options_.mode == VislamMode::Map) return T_wi_;
  const Vec6 dxi = dx.head<6>();
  return invariant() ? compose(se3Exp(dxi), T_wi_) : liePlus(T_wi_, dxi);
}

Vec3 VislamEkf::correctedPsi(int slot, const Eigen::VectorXd& dx) const {
  return slots_[static_cast<std::size_t>(slot)].psi + dx.segment<3>(offsetOf(slot));
}

SE3 VislamEkf::correctedAnchor(int anchor, const Eigen::VectorXd& dx) const {
  const Anchor& a = anchors_[static_cast<std::size_t>(anchor)];
  if (options_.mode == VislamMode::Map) return a.T_wa;
  return compose(se3Exp(Vec6(dx.segment<6>(a.off))), a.T_wa);
}

Vec3 VislamEkf::correctedLandmark(int slot, const Eigen::VectorXd& dx) const {
  const Vec3& m = slots_[static_cast<std::size_t>(slot)].m_w;
  const Vec3 dm = dx.segment<3>(offsetOf(slot));
  if (!invariant()) return m + dm;
  // The group exponential of SE_{1+N}(3): m <- Exp(dphi) m + Jl(dphi) dm.
  const Vec3 dphi = options_.mode == VislamMode::Map ? Vec3::Zero() : Vec3(dx.segment<3>(3));
  return so3Exp(dphi) * m + so3LeftJacobian(dphi) * dm;
}

void VislamEkf::fuse(std::vector<Observation>& obs) {
  if (obs.empty()) return;
  const bool pose_estimated = options_.mode != VislamMode::Map;
  const int m = static_cast<int>(obs.size());
  const int M = 3 * m;
  auto P = P_.topLeftCorner(n_, n_);
  Eigen::MatrixXd PHt(n_, M), S(M, M), Bt;
  Eigen::VectorXd nu(M), w, dx = Eigen::VectorXd::Zero(n_);
  // Gauss-Newton on the frame's measurements (the iterated EKF): iteration i linearises at the
  // prior moved by dx_i and takes dx_{i+1} = K_i (nu_i + H_i dx_i), K_i = P H_i^T S_i^-1 with the
  // prior P; the last K_i and H_i update P. One iteration is the EKF.
  for (int it = 0; it < options_.update_iterations; ++it) {
    if (it > 0) {
      const SE3 T = correctedPose(dx);
      for (Observation& o : obs) {
        if (o.anchor >= 0)
          linearise(o, T, Vec3::Zero(), correctedAnchor(o.anchor, dx), correctedPsi(o.slot, dx));
        else
          linearise(o, T, o.slot >= 0 ? correctedLandmark(o.slot, dx) : known_.at(o.id).m_w, SE3{}, Vec3::Zero());
      }
    }
    // P H^T column block by column block: the pose columns and one landmark's, O(n m).
    for (int k = 0; k < m; ++k) {
      const Observation& o = obs[static_cast<std::size_t>(k)];
      auto col = PHt.middleCols<3>(3 * k);
      if (pose_estimated)
        col.noalias() = P.leftCols<6>() * o.H_T.transpose();
      else
        col.setZero();
      if (o.slot >= 0) col.noalias() += P.middleCols<3>(offsetOf(o.slot)) * o.H_m.transpose();
      if (o.anchor >= 0 && pose_estimated)
        col.noalias() += P.middleCols<6>(anchors_[static_cast<std::size_t>(o.anchor)].off) * o.H_A.transpose();
    }
    // S = H (P H^T) + R, reading only the rows of each measurement's blocks, O(m^2); the
    // innovation of the linearisation about the iterate, nu_i + H_i dx_i.
    for (int k = 0; k < m; ++k) {
      const Observation& o = obs[static_cast<std::size_t>(k)];
      auto rows = S.middleRows<3>(3 * k);
      Vec3 nu_k = o.nu;
      if (pose_estimated) {
        rows.noalias() = o.H_T * PHt.topRows<6>();
        if (it > 0) nu_k.noalias() += o.H_T * dx.head<6>();
      } else {
        rows.setZero();
      }
      if (o.slot >= 0) {
        rows.noalias() += o.H_m * PHt.middleRows<3>(offsetOf(o.slot));
        if (it > 0) nu_k.noalias() += o.H_m * dx.segment<3>(offsetOf(o.slot));
      }
      if (o.anchor >= 0 && pose_estimated) {
        const int a_off = anchors_[static_cast<std::size_t>(o.anchor)].off;
        rows.noalias() += o.H_A * PHt.middleRows<6>(a_off);
        if (it > 0) nu_k.noalias() += o.H_A * dx.segment<6>(a_off);
      }
      S.block<3, 3>(3 * k, 3 * k) += o.R;
      nu.segment<3>(3 * k) = nu_k;
    }
    S = 0.5 * (S + S.transpose()).eval();
    Eigen::LLT<Eigen::MatrixXd> llt(S);
    if (llt.info() != Eigen::Success) {
      divergence_ = "frame " + std::to_string(report_.frame) + ": innovation covariance of " + std::to_string(m) +
                    " measurements not positive definite";
      obs.clear();
      return;
    }
    // S = L L^T, B = P H^T L^-T: the correction B (L^-1 nu), the posterior P - B B^T.
    Bt = PHt.transpose();
    llt.matrixL().solveInPlace(Bt);
    w = nu;
    llt.matrixL().solveInPlace(w);
    if (it == 0) {  // the NIS of the prior linearisation
      report_.nis = w.squaredNorm();
      report_.nis_dof = M;
    }
    Eigen::VectorXd next(n_);
    next.noalias() = Bt.transpose() * w;
    const double step = (next - dx).cwiseAbs().maxCoeff();
    dx = next;
    report_.iterations = it + 1;
    if (!(step > options_.iteration_tolerance)) break;
  }
  P.selfadjointView<Eigen::Lower>().rankUpdate(Bt.transpose(), -1.0);
  P.triangularView<Eigen::StrictlyUpper>() = P.transpose();
  const SE3 T_new = correctedPose(dx);
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    Slot& sl = slots_[k];
    if (sl.anchor >= 0) {
      sl.psi = correctedPsi(static_cast<int>(k), dx);
      continue;
    }
    sl.m_w = correctedLandmark(static_cast<int>(k), dx);
  }
  for (std::size_t j = 0; j < anchors_.size(); ++j) anchors_[j].T_wa = correctedAnchor(static_cast<int>(j), dx);
  for (Slot& sl : slots_)
    if (sl.anchor >= 0 && sl.psi(2) != 0.0) sl.m_w = anchoredPoint(anchors_[static_cast<std::size_t>(sl.anchor)].T_wa, sl.psi);
  T_wi_ = T_new;
  if (invariant() || !pose_estimated || !options_.reset_covariance) return;
  // The error about the corrected pose is Jr_SE3(dxi) times the error about the prior one.
  const Mat6 G = se3RightJacobian(Vec6(dx.head<6>()));
  lin_.G = G;
  P.topRows<6>() = (G * P.topRows<6>()).eval();
  P.leftCols<6>() = (P.leftCols<6>() * G.transpose()).eval();
}

LandmarkEstimate VislamEkf::estimateOf(int id, const Vec3& m_w, const Mat3& Pm, int first_frame) const {
  LandmarkEstimate e;
  e.id = id;
  e.kind = LandmarkKind::Xyz;
  e.euclidean = true;
  e.p_w = m_w;
  e.P_p = Pm;
  e.first_frame = first_frame;
  const double largest = Eigen::SelfAdjointEigenSolver<Mat3>(Pm, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
  const Vec3 c_w = compose(T_wi_, rig_.T_imu_cam).t;
  e.converged = std::sqrt(std::max(largest, 0.0)) < options_.converged_ratio * (m_w - c_w).norm();
  return e;
}

void VislamEkf::removeSlot(int k) {
  const int off = offsetOf(k);
  const Slot& s = slots_[static_cast<std::size_t>(k)];
  left_state_[s.id] = estimateOf(s.id, s.m_w, landmarkCovariance(k, P_), s.first_frame);
  slot_of_.erase(s.id);
  const int last = static_cast<int>(slots_.size()) - 1;
  if (k != last) {
    // Move the last landmark into the freed rows and columns (its diagonal block follows).
    const int lo = offsetOf(last);
    P_.block(off, 0, 3, n_) = P_.block(lo, 0, 3, n_);
    P_.block(0, off, n_, 3) = P_.block(0, lo, n_, 3);
    slots_[static_cast<std::size_t>(k)] = slots_[static_cast<std::size_t>(last)];
    slots_[static_cast<std::size_t>(k)].off = off;
    slot_of_[slots_[static_cast<std::size_t>(k)].id] = k;
  }
  slots_.pop_back();
  P_.block(n_ - 3, 0, 3, n_).setZero();
  P_.block(0, n_ - 3, n_, 3).setZero();
  n_ -= 3;
}

void VislamEkf::dropStale(int frame) {
  if (anchored()) {
    std::vector<int> stale;
    for (int k = 0; k < static_cast<int>(slots_.size()); ++k)
      if (frame - slots_[static_cast<std::size_t>(k)].last_fused >= options_.drop_after_frames) stale.push_back(k);
    report_.dropped += static_cast<int>(stale.size());
    if (!stale.empty()) compact(stale);
    return;
  }
  for (int k = static_cast<int>(slots_.size()) - 1; k >= 0; --k) {
    if (frame - slots_[static_cast<std::size_t>(k)].last_fused >= options_.drop_after_frames) {
      removeSlot(k);
      ++report_.dropped;
    }
  }
}

int VislamEkf::appendBlock(int size) {
  const int off = n_;
  if (n_ + size > P_.rows()) {
    const Eigen::Index cap = std::max<Eigen::Index>(n_ + size, P_.rows() + P_.rows() / 2);
    Eigen::MatrixXd grown = Eigen::MatrixXd::Zero(cap, cap);
    grown.topLeftCorner(n_, n_) = P_.topLeftCorner(n_, n_);
    P_.swap(grown);
  }
  P_.block(off, 0, size, n_ + size).setZero();
  P_.block(0, off, n_ + size, size).setZero();
  n_ += size;
  return off;
}

void VislamEkf::compact(const std::vector<int>& slots) {
  std::vector<char> drop_slot(slots_.size(), 0);
  for (int k : slots) {
    const Slot& sl = slots_[static_cast<std::size_t>(k)];
    drop_slot[static_cast<std::size_t>(k)] = 1;
    const bool finite = sl.anchor < 0 || sl.psi(2) > 0.0;
    left_state_[sl.id] = estimateOf(sl.id, sl.m_w, finite ? landmarkCovariance(k, P_) : Mat3::Zero(), sl.first_frame);
    if (!finite) left_state_[sl.id].euclidean = left_state_[sl.id].converged = false;
    if (sl.anchor >= 0) --anchors_[static_cast<std::size_t>(sl.anchor)].users;
  }
  // Rows kept, in their order: the pose, the anchors with landmarks, the landmarks kept.
  std::vector<char> drop_row(static_cast<std::size_t>(n_), 0);
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (drop_slot[k]) std::fill_n(drop_row.begin() + slots_[k].off, 3, 1);
  for (const Anchor& a : anchors_)
    if (a.users == 0) std::fill_n(drop_row.begin() + a.off, 6, 1);
  std::vector<int> keep, new_row(static_cast<std::size_t>(n_), -1);
  for (int i = 0; i < n_; ++i)
    if (!drop_row[static_cast<std::size_t>(i)]) {
      new_row[static_cast<std::size_t>(i)] = static_cast<int>(keep.size());
      keep.push_back(i);
    }
  const int n = static_cast<int>(keep.size());
  const Eigen::MatrixXd kept = P_(keep, keep);
  P_.topLeftCorner(n_, n_).setZero();
  P_.topLeftCorner(n, n) = kept;
  n_ = n;
  std::vector<int> new_anchor(anchors_.size(), -1);
  std::vector<Anchor> anchors;
  for (std::size_t j = 0; j < anchors_.size(); ++j) {
    if (anchors_[j].users == 0) continue;
    Anchor a = anchors_[j];
    a.off = new_row[static_cast<std::size_t>(a.off)];
    new_anchor[j] = static_cast<int>(anchors.size());
    anchors.push_back(a);
  }
  if (anchor_of_frame_ >= 0) anchor_of_frame_ = new_anchor[static_cast<std::size_t>(anchor_of_frame_)];
  anchors_ = std::move(anchors);
  std::vector<Slot> kept_slots;
  slot_of_.clear();
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    if (drop_slot[k]) continue;
    Slot sl = slots_[k];
    sl.off = new_row[static_cast<std::size_t>(sl.off)];
    if (sl.anchor >= 0) sl.anchor = new_anchor[static_cast<std::size_t>(sl.anchor)];
    slot_of_[sl.id] = static_cast<int>(kept_slots.size());
    kept_slots.push_back(sl);
  }
  slots_ = std::move(kept_slots);
}

void VislamEkf::addLandmarks(const StereoFrame& frame, const std::vector<int>& candidates,
                             const std::vector<Eigen::Vector2d>& occupied) {
  int free = options_.max_landmarks - static_cast<int>(slots_.size());
  if (free <= 0 || candidates.empty()) return;
  const int cells = options_.grid_cols * options_.grid_rows;
  auto cellOf = [&](const Eigen::Vector2d& px) {
    const int c = std::clamp(static_cast<int>(std::floor(px.x() / rig_.width * options_.grid_cols)), 0, options_.grid_cols - 1);
    const int r = std::clamp(static_cast<int>(std::floor(px.y() / rig_.height * options_.grid_rows)), 0, options_.grid_rows - 1);
    return r * options_.grid_cols + c;
  };
  std::vector<int> count(static_cast<std::size_t>(cells), 0);
  for (const auto& px : occupied) ++count[static_cast<std::size_t>(cellOf(px))];
  // Per cell, the candidate of smallest id.
  std::vector<int> best(static_cast<std::size_t>(cells), -1);
  for (int i : candidates) {
    const StereoFeature& f = frame.features[static_cast<std::size_t>(i)];
    int& b = best[static_cast<std::size_t>(cellOf(f.z.head<2>()))];
    if (b < 0 || f.id < frame.features[static_cast<std::size_t>(b)].id) b = i;
  }
  std::vector<int> order;
  for (int c = 0; c < cells; ++c)
    if (best[static_cast<std::size_t>(c)] >= 0) order.push_back(c);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const int ca = count[static_cast<std::size_t>(a)], cb = count[static_cast<std::size_t>(b)];
    if (ca != cb) return ca < cb;
    return frame.features[static_cast<std::size_t>(best[static_cast<std::size_t>(a)])].id <
           frame.features[static_cast<std::size_t>(best[static_cast<std::size_t>(b)])].id;
  });
  for (int c : order) {
    if (free-- <= 0) break;
    addLandmark(frame.features[static_cast<std::size_t>(best[static_cast<std::size_t>(c)])], report_.frame);
    ++report_.added;
  }
}

void VislamEkf::addLandmark(const StereoFeature& f, int frame) {
  if (anchored()) {
    if (anchor_of_frame_ < 0) {
      // Clone the camera pose: A = T_wi T_ic has T_wi's left error, so the new block's rows
      // are the pose's (zero in Map mode, whose poses are given).
      Anchor a;
      a.T_wa = compose(T_wi_, rig_.T_imu_cam);
      a.frame = frame;
      a.off = appendBlock(6);
      if (options_.mode != VislamMode::Map) {
        P_.block(a.off, 0, 6, a.off) = P_.block(0, 0, 6, a.off);
        P_.block(0, a.off, a.off, 6) = P_.block(a.off, 0, 6, a.off).transpose();
        P_.block<6, 6>(a.off, a.off) = P_.topLeftCorner<6, 6>();
      }
      anchor_of_frame_ = static_cast<int>(anchors_.size());
      anchors_.push_back(a);
    }
    Anchor& a = anchors_[static_cast<std::size_t>(anchor_of_frame_)];
    Mat34 J_psi_z;
    Slot s;
    s.id = f.id;
    s.psi = anchoredFromStereo(rig_, f.z, &J_psi_z);
    s.anchor = anchor_of_frame_;
    s.m_w = anchoredPoint(a.T_wa, s.psi);  // rho > 0: the disparity passed its test
    s.m_first = s.m_w;
    s.first_frame = frame;
    s.last_fused = frame;
    // psi depends on this frame's pixels only: no cross-covariance with the state.
    s.off = appendBlock(3);
    const Mat3 Ppsi = f.sigma * f.sigma * J_psi_z * J_psi_z.transpose();
    P_.block<3, 3>(s.off, s.off) = 0.5 * (Ppsi + Ppsi.transpose());
    ++a.users;
    slot_of_[f.id] = static_cast<int>(slots_.size());
    slots_.push_back(s);
    return;
  }
  Mat34 J_m_z;
  Mat36 J_m_T;
  const Vec3 m_w = stereoTriangulate(rig_, T_wi_, f.z, &J_m_z, &J_m_T);
  // Invariant error: m_true = R_err (R q_i + p) + rho + R dq_i, so dm = rho + J_m_z dz.
  if (invariant()) J_m_T << Mat3::Identity(), Mat3::Zero();
  const int off = n_;
  // Rows of the new block: J_m_T P_x* (its cross-covariance with the pose and, through the
  // pose, with every landmark), and its own block with the pixel noise.
  P_.block(off, 0, 3, n_).noalias() = J_m_T * P_.block(0, 0, 6, n_);
  P_.block(0, off, n_, 3) = P_.block(off, 0, 3, n_).transpose();
  const Mat3 Pmm = J_m_T * P_.topLeftCorner<6, 6>() * J_m_T.transpose() +
                   f.sigma * f.sigma * J_m_z * J_m_z.transpose();
  P_.block<3, 3>(off, off) = 0.5 * (Pmm + Pmm.transpose());
  n_ += 3;
  Slot s;
  s.id = f.id;
  s.off = off;
  s.m_w = m_w;
  s.m_first = m_w;
  s.first_frame = frame;
  s.last_fused = frame;
  slot_of_[f.id] = static_cast<int>(slots_.size());
  slots_.push_back(s);
}

bool VislamEkf::checkHealthy(int frame) {
  const auto P = P_.topLeftCorner(n_, n_);
  std::string problem;
  bool landmarks_finite = true;
  for (const Slot& s : slots_) landmarks_finite = landmarks_finite && s.m_w.allFinite();
  if (!T_wi_.R.allFinite() || !T_wi_.t.allFinite() || !landmarks_finite) {
    problem = "non-finite state";
  } else if (!P.allFinite()) {
    problem = "non-finite covariance";
  } else if (P.diagonal().minCoeff() < 0.0) {
    problem = "negative variance";
  } else {
    const Mat6 Pxx = P.topLeftCorner<6, 6>();
    const double scale = std::max(Pxx.diagonal().maxCoeff(), 1e-300);
    if (Eigen::SelfAdjointEigenSolver<Mat6>(Pxx, Eigen::EigenvaluesOnly).eigenvalues().minCoeff() < -1e-9 * scale)
      problem = "pose covariance not positive semi-definite";
    else if (options_.full_psd_check_every > 0 && frame % options_.full_psd_check_every == 0) {
      Eigen::LDLT<Eigen::MatrixXd> ldlt(P);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) problem = "covariance not positive semi-definite";
    }
  }
  if (problem.empty()) return true;
  divergence_ = "frame " + std::to_string(frame) + ": " + problem;
  return false;
}

Eigen::MatrixXd VislamEkf::noiseMap() const {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n_, 6);
  L.topRows<6>().setIdentity();
  // Anchored landmarks and anchors do not move with the pose's noise (their rows stay 0).
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (slots_[k].anchor < 0) L.block<3, 3>(offsetOf(static_cast<int>(k)), 3) = hat(slots_[k].m_w);
  return L;
}

void VislamEkf::flushNoise() {
  if (!invariant() || Q_pending_.isZero(0.0)) return;
  // X exp(n) with a pose-only n moves the error by Ad_X n: the pose part Ad(T) n (accumulated in
  // Q_pending_ as w = Ad(T) n) and each landmark's [m_i]x w_phi.
  const Mat6 Q = 0.5 * (Q_pending_ + Q_pending_.transpose());
  Q_pending_.setZero();
  auto P = P_.topLeftCorner(n_, n_);
  if (n_ == 6) {
    P.topLeftCorner<6, 6>() += Q;
    return;
  }
  const Eigen::MatrixXd L = noiseMap();
  const Eigen::MatrixXd LQ = L * Q;
  P.noalias() += LQ * L.transpose();
}

Eigen::MatrixXd VislamEkf::covariance() const {
  Eigen::MatrixXd P = P_.topLeftCorner(n_, n_);
  if (invariant() && !Q_pending_.isZero(0.0)) {
    const Eigen::MatrixXd L = noiseMap();
    P.noalias() += L * Q_pending_ * L.transpose();
  }
  return P;
}

Mat6 VislamEkf::imuCovariance() const {
  const Mat6 Pxx = P_.topLeftCorner<6, 6>() + Q_pending_;
  if (!invariant()) return Pxx;
  const Mat6 Ai = se3Adjoint(inverse(T_wi_));
  const Mat6 P = Ai * Pxx * Ai.transpose();
  return 0.5 * (P + P.transpose());
}

Mat3 VislamEkf::landmarkCovariance(int k, const Eigen::MatrixXd& P) const {
  const int off = offsetOf(k);
  const Slot& sl = slots_[static_cast<std::size_t>(k)];
  if (sl.anchor >= 0) {
    if (sl.psi(2) == 0.0) return Mat3::Constant(INFINITY);
    // m = A [alpha, beta, 1] / rho: first order in the anchor's left error and psi.
    const int a_off = anchors_[static_cast<std::size_t>(sl.anchor)].off;
    Mat36 J_A;
    Mat33 J_psi;
    anchoredPoint(anchors_[static_cast<std::size_t>(sl.anchor)].T_wa, sl.psi, &J_A, &J_psi);
    const Mat3 cross = J_A * P.block<6, 3>(a_off, off) * J_psi.transpose();
    const Mat3 C = J_A * P.block<6, 6>(a_off, a_off) * J_A.transpose() + cross + cross.transpose() +
                   J_psi * P.block<3, 3>(off, off) * J_psi.transpose();
    return 0.5 * (C + C.transpose());
  }
  const Mat3 Pmm = P.block<3, 3>(off, off);
  if (!invariant()) return Pmm;
  // m_true = Exp(phi) m + dm = m + dm - [m]x phi to first order.
  const Mat3 M = -hat(slots_[static_cast<std::size_t>(k)].m_w);
  const Mat3 Pmp = P.block<3, 3>(off, 3);
  const Mat3 C = Pmm + M * P.block<3, 3>(3, 3) * M.transpose() + Pmp * M.transpose() + M * Pmp.transpose();
  return 0.5 * (C + C.transpose());
}

std::vector<int> VislamEkf::stateIds() const {
  std::vector<int> ids;
  for (const Slot& s : slots_) ids.push_back(s.id);
  return ids;
}

FeatureRole VislamEkf::role(int id) const {
  return slot_of_.count(id) || known_.count(id) ? FeatureRole::Mapped : FeatureRole::Unknown;
}

std::optional<CameraEstimate> VislamEkf::camera() const {
  CameraEstimate c;
  c.t = t_;
  c.T_wc = compose(T_wi_, rig_.T_imu_cam);
  const Mat6 J = cameraNeesJacobian(T_wi_, rig_.T_imu_cam);
  const Mat6 Pc = J * imuCovariance() * J.transpose();
  c.P_pose = 0.5 * (Pc + Pc.transpose());
  // The body twist the filter predicts with, in the camera's terms.
  c.v_w = T_wi_.R * u_.head<3>();
  c.omega_c = rig_.T_imu_cam.R.transpose() * u_.tail<3>();
  return c;
}

std::vector<LandmarkEstimate> VislamEkf::landmarks() const {
  std::map<int, LandmarkEstimate> out = left_state_;
  for (const auto& [id, k] : known_) {
    LandmarkEstimate e = estimateOf(id, k.m_w, k.P, 0);
    e.known = true;
    out[id] = e;
  }
  const Eigen::MatrixXd P = slots_.empty() ? Eigen::MatrixXd() : covariance();
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    const Slot& sl = slots_[k];
    if (sl.anchor >= 0 && !(sl.psi(2) > 0.0)) {  // at or beyond infinity: no Euclidean point
      LandmarkEstimate e = estimateOf(sl.id, sl.m_w, Mat3::Zero(), sl.first_frame);
      e.euclidean = e.converged = false;
      out[sl.id] = e;
      continue;
    }
    out[sl.id] = estimateOf(sl.id, sl.m_w, landmarkCovariance(static_cast<int>(k), P), sl.first_frame);
  }
  std::vector<LandmarkEstimate> v;
  v.reserve(out.size());
  for (auto& [id, e] : out) v.push_back(e);
  return v;
}

EstimatorFrameReport VislamEkf::frameReport() const {
  EstimatorFrameReport r;
  r.measured = report_.matched + report_.rejected.gated + report_.rejected.behind_camera;
  r.predicted_visible = r.measured;
  r.matched = report_.matched;
  r.gated = report_.rejected.gated;
  r.landmarks = report_.landmarks;
  r.added = report_.added;
  r.deleted = report_.dropped;
  r.nis = report_.nis;
  r.nis_dof = report_.nis_dof;
  return r;
}

EstimatorHealth VislamEkf::health() const {
  EstimatorHealth h;
  h.diverged = diverged();
  h.reason = divergence_;
  h.innovation = innovation_health_.report();
  return h;
}

}  // namespace slam
