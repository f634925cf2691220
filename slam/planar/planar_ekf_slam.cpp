#include "slam/planar/planar_ekf_slam.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "slam/planar/range_bearing.hpp"

namespace slam {

namespace {

constexpr int kRobotKind = 0;
constexpr int kLandmarkKind = 1;

// The 5 x 3 basis of the unobservable subspace of the [robot, landmark] columns (Huang et al.
// 2010, eq. 40): a global translation moves every position by the same amount, a global
// rotation about the origin moves position p by J p dtheta and the heading by dtheta.
Eigen::Matrix<double, 5, 3> nullBasis(const Vec2& p_R, const Vec2& p_L) {
  Eigen::Matrix<double, 5, 3> N = Eigen::Matrix<double, 5, 3>::Zero();
  const Mat2 J = perpMatrix();
  N.block<2, 2>(0, 0).setIdentity();
  N.block<2, 1>(0, 2) = J * p_R;
  N(2, 2) = 1.0;
  N.block<2, 2>(3, 0).setIdentity();
  N.block<2, 1>(3, 2) = J * p_L;
  return N;
}

}  // namespace

const char* linearisationName(Linearisation l) {
  switch (l) {
    case Linearisation::Standard: return "ekf_slam";
    case Linearisation::Ideal: return "ideal_ekf";
    case Linearisation::FirstEstimates: return "fej_ekf";
    case Linearisation::ObservabilityConstrained: return "oc_ekf";
  }
  return "?";
}

PlanarEkfSlam::PlanarEkfSlam(const PlanarEkfOptions& options, const PlanarTruth* truth)
    : options_(options), state_(3 + 2 * 32) {
  if (!(options.sigma_range > 0.0) || !(options.sigma_bearing > 0.0))
    throw std::invalid_argument("PlanarEkfOptions: sigma_range and sigma_bearing must be > 0");
  if (!options.initial_pose.allFinite() || !options.initial_covariance.allFinite())
    throw std::invalid_argument("PlanarEkfOptions: initial_pose and initial_covariance must be finite");
  if ((options.initial_covariance - options.initial_covariance.transpose()).cwiseAbs().maxCoeff() > 1e-12 ||
      options.initial_covariance.diagonal().minCoeff() < 0.0)
    throw std::invalid_argument("PlanarEkfOptions: initial_covariance must be symmetric with a non-negative diagonal");
  if (options.linearisation == Linearisation::Ideal) {
    if (!truth) throw std::invalid_argument("PlanarEkfSlam: the ideal EKF needs the true initial pose");
    true_pose_ = truth->robot;
  }
  Vec3 x0 = options.initial_pose;
  x0(2) = wrapAngle(x0(2));
  robot_ = state_.addBlock(kRobotKind, x0, options.initial_covariance);
  propagated_pose_ = x0;
}

Vec3 PlanarEkfSlam::pose() const { return state_.segment(robot_); }

Mat3 PlanarEkfSlam::poseCovariance() const { return state_.P().block<3, 3>(0, 0); }

bool PlanarEkfSlam::hasLandmark(int id) const { return landmarks_.count(id) > 0; }

Vec2 PlanarEkfSlam::landmark(int id) const { return state_.segment(landmarks_.at(id).block); }

Mat2 PlanarEkfSlam::landmarkCovariance(int id) const {
  const int off = state_.block(landmarks_.at(id).block).offset;
  return state_.P().block<2, 2>(off, off);
}

const Vec2& PlanarEkfSlam::trueLandmark(const PlanarTruth* truth, int id) const {
  if (!truth || !truth->landmarks || id >= static_cast<int>(truth->landmarks->size()))
    throw std::invalid_argument("PlanarEkfSlam: the ideal EKF needs the true position of landmark " +
                                std::to_string(id));
  return (*truth->landmarks)[static_cast<std::size_t>(id)];
}

void PlanarEkfSlam::propagate(const Vec3& d, const Mat3& Q_d, const PlanarTruth* truth) {
  const Vec3 x = pose();
  Mat3 J_out_x, J_out_d;
  const Vec3 x_new = odometryMotion(x, d, &J_out_x, &J_out_d);
  Mat3 Phi = J_out_x;  // Standard: [[I, J (p_{k+1|k} - p_{k|k})], [0, 1]] at x_{k|k}
  Mat3 G = J_out_d;
  switch (options_.linearisation) {
    case Linearisation::Standard:
      break;
    case Linearisation::Ideal: {
      if (!truth) throw std::invalid_argument("PlanarEkfSlam::propagate: the ideal EKF needs the true pose");
      // Phi and G of the motion at the true poses (Huang et al. 2010, section 7: "ideal EKF").
      Phi.block<2, 1>(0, 2) = perpMatrix() * (truth->robot.head<2>() - true_pose_.head<2>());
      G.topLeftCorner<2, 2>() = rotation2(true_pose_(2));
      true_pose_ = truth->robot;
      break;
    }
    case Linearisation::FirstEstimates:
    case Linearisation::ObservabilityConstrained:
      // Huang et al. 2010, eq. (50): the robot positions in Phi_k are the first estimates
      // p_{k+1|k} and p_{k|k-1}, so that Phi_{k+1} Phi_k telescopes and Phi_k maps the
      // unobservable basis at p_{k|k-1} onto the one at p_{k+1|k}. G stays at x_{k|k}: it
      // does not enter the observability matrix.
      Phi.block<2, 1>(0, 2) = perpMatrix() * (x_new.head<2>() - propagated_pose_.head<2>());
      break;
  }
  state_.propagateBlock(robot_, x_new, Phi, G * Q_d * G.transpose());
  propagated_pose_ = x_new;
  last_Phi_ = Phi;
}

bool PlanarEkfSlam::removeLandmark(int id) {
  const auto it = landmarks_.find(id);
  if (it == landmarks_.end()) return false;
  state_.removeBlock(it->second.block);
  landmarks_.erase(it);
  landmark_order_.erase(std::find(landmark_order_.begin(), landmark_order_.end(), id));
  return true;
}

Mat2 PlanarEkfSlam::measurementNoise() const {
  return Vec2(options_.sigma_range * options_.sigma_range, options_.sigma_bearing * options_.sigma_bearing).asDiagonal();
}

void PlanarEkfSlam::predictAll(std::vector<Vec2>* z_hat, Eigen::MatrixXd* C) const {
  const Vec3 x_R = pose();
  const int L = static_cast<int>(landmark_order_.size());
  const int n = state_.dim();
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2 * L, n);
  z_hat->assign(static_cast<std::size_t>(L), Vec2::Zero());
  const int r0 = state_.block(robot_).offset;
  for (int i = 0; i < L; ++i) {
    const LandmarkSlot& slot = landmarks_.at(landmark_order_[static_cast<std::size_t>(i)]);
    Mat23 H_R;
    Mat2 H_L;
    (*z_hat)[static_cast<std::size_t>(i)] = rangeBearing(x_R, state_.segment(slot.block), &H_R, &H_L);
    H.block<2, 3>(2 * i, r0) = H_R;
    H.block<2, 2>(2 * i, state_.block(slot.block).offset) = H_L;
  }
  *C = H * state_.P() * H.transpose();
  *C = 0.5 * (*C + C->transpose());
}

UpdateReport PlanarEkfSlam::observe(const std::vector<RangeBearingObservation>& zs, const PlanarTruth* truth) {
  const bool ideal = options_.linearisation == Linearisation::Ideal;
  if (ideal && !truth) throw std::invalid_argument("PlanarEkfSlam::observe: the ideal EKF needs the true states");
  const Mat2 R = Vec2(options_.sigma_range * options_.sigma_range,
                      options_.sigma_bearing * options_.sigma_bearing)
                     .asDiagonal();
  const Vec3 x_R = pose();
  std::vector<Measurement> batch;
  last_H_.clear();
  for (const RangeBearingObservation& o : zs) {
    if (o.landmark < 0) throw std::invalid_argument("PlanarEkfSlam::observe: landmark id must be >= 0");
    auto it = landmarks_.find(o.landmark);
    if (it == landmarks_.end()) {
      // New landmark at the propagated pose (before the batch update, so its initialisation
      // point is the robot's first estimate of this step, the one FEJ linearises at).
      Mat23 J_pL_xR;
      Mat2 J_pL_z;
      const Vec2 p_L = landmarkFromRangeBearing(x_R, o.z, &J_pL_xR, &J_pL_z);
      if (ideal) {
        const Vec2& l_true = trueLandmark(truth, o.landmark);
        landmarkFromRangeBearing(truth->robot, rangeBearing(truth->robot, l_true), &J_pL_xR, &J_pL_z);
      }
      LandmarkSlot slot;
      slot.block = state_.addBlockFrom(kLandmarkKind, p_L, {{robot_, 0, J_pL_xR}}, J_pL_z * R * J_pL_z.transpose());
      slot.first_estimate = p_L;
      landmarks_.emplace(o.landmark, slot);
      landmark_order_.push_back(o.landmark);
      continue;
    }
    const Vec2 p_L = state_.segment(it->second.block);
    Mat23 H_R;
    Mat2 H_L;
    const Vec2 z_pred = rangeBearing(x_R, p_L, &H_R, &H_L);
    switch (options_.linearisation) {
      case Linearisation::Standard:
        break;
      case Linearisation::Ideal:
        rangeBearing(truth->robot, trueLandmark(truth, o.landmark), &H_R, &H_L);
        break;
      case Linearisation::FirstEstimates:
        // Huang et al. 2010, eq. (52): the robot at its propagated estimate x_{k|k-1}, the
        // landmark at its first estimate.
        rangeBearing(propagated_pose_, it->second.first_estimate, &H_R, &H_L);
        break;
      case Linearisation::ObservabilityConstrained: {
        // H* = argmin |H* - H|_F subject to H* N = 0: H* = H (I - N (N^T N)^-1 N^T), N the
        // unobservable basis at the points Phi carried it to (robot p_{k|k-1}, the landmark's
        // first estimate).
        const Eigen::Matrix<double, 5, 3> N = nullBasis(propagated_pose_.head<2>(), it->second.first_estimate);
        Eigen::Matrix<double, 2, 5> H;
        H << H_R, H_L;
        const Eigen::Matrix3d NtN = N.transpose() * N;
        const Eigen::Matrix<double, 2, 5> Hs = H - (H * N) * NtN.ldlt().solve(N.transpose());
        H_R = Hs.leftCols<3>();
        H_L = Hs.rightCols<2>();
        break;
      }
    }
    Measurement m;
    m.innovation = rangeBearingInnovation(o.z, z_pred);
    m.R = R;
    m.H = {{robot_, 0, H_R}, {it->second.block, 0, H_L}};
    m.tag = o.landmark;
    batch.push_back(std::move(m));
    last_H_.push_back({o.landmark, H_R, H_L});
  }
  UpdateReport rep;
  if (!batch.empty()) {
    rep = ekfUpdate(state_, batch, UpdateOptions{});
    auto x = state_.segment(robot_);
    x(2) = wrapAngle(x(2));
  }
  if (ideal) true_pose_ = truth->robot;
  return rep;
}

}  // namespace slam
