#include "slam/planar/robocentric_ekf_slam.hpp"

#include <Eigen/Dense>
#include <stdexcept>

#include "slam/planar/pose_composition.hpp"
#include "slam/planar/range_bearing.hpp"

namespace slam {

RobocentricEkfSlam::RobocentricEkfSlam(const PlanarEkfOptions& options, const PlanarTruth*)
    : options_(options), state_(3 + 2 * 32) {
  if (!(options.sigma_range > 0.0) || !(options.sigma_bearing > 0.0))
    throw std::invalid_argument("PlanarEkfOptions: sigma_range and sigma_bearing must be > 0");
  Mat3 J;
  const Vec3 x_WR = invertPose(options.initial_pose, &J);
  world_ = state_.addBlock(0, x_WR, J * options.initial_covariance * J.transpose());
}

Vec3 RobocentricEkfSlam::pose() const { return invertPose(state_.segment(world_)); }

Mat3 RobocentricEkfSlam::poseCovariance() const {
  Mat3 J;
  invertPose(state_.segment(world_), &J);
  return J * state_.P().block<3, 3>(0, 0) * J.transpose();
}

Vec2 RobocentricEkfSlam::landmark(int id) const {
  return transformPoint(pose(), state_.segment(landmarks_.at(id)));
}

Mat2 RobocentricEkfSlam::landmarkCovariance(int id) const {
  const StateBlock& b = state_.block(landmarks_.at(id));
  Mat3 J_inv;
  const Vec3 x_RW = invertPose(state_.segment(world_), &J_inv);
  Mat23 J_a;
  Mat2 J_p;
  transformPoint(x_RW, state_.segment(landmarks_.at(id)), &J_a, &J_p);
  Eigen::Matrix<double, 2, 5> J;
  J << J_a * J_inv, J_p;
  Eigen::Matrix<double, 5, 5> P;
  const auto S = state_.P();
  P.topLeftCorner<3, 3>() = S.block<3, 3>(0, 0);
  P.topRightCorner<3, 2>() = S.block<3, 2>(0, b.offset);
  P.bottomLeftCorner<2, 3>() = S.block<2, 3>(b.offset, 0);
  P.bottomRightCorner<2, 2>() = S.block<2, 2>(b.offset, b.offset);
  return J * P * J.transpose();
}

void RobocentricEkfSlam::propagate(const Vec3& d, const Mat3& Q_d, const PlanarTruth*) {
  const int n = state_.dim();
  // F is block diagonal (F_b per element), G = d e' / d d stacked (n x 3):
  // P <- F P F^T + G Q_d G^T, applied block row by block row, then block column by block
  // column (O(n^2), no dense F).
  struct ElementJacobian {
    int offset;
    int size;
    Eigen::MatrixXd F;
  };
  std::vector<ElementJacobian> blocks;
  // Every landmark's block: ((-) d) (+) p = R(-d_theta) (p - d_p), whatever p is.
  last_F_L_ = Eigen::Rotation2Dd(-d(2)).toRotationMatrix();
  Eigen::MatrixXd G(n, 3);
  Mat3 J_inv_d;
  const Vec3 d_inv = invertPose(d, &J_inv_d);
  {
    Mat3 J_a, J_b;
    const Vec3 x_new = composePoses(d_inv, state_.segment(world_), &J_a, &J_b);
    blocks.push_back({0, 3, J_b});
    last_F_W_ = J_b;
    G.topRows<3>() = J_a * J_inv_d;
    state_.segment(world_) = x_new;
  }
  for (int id : landmark_order_) {
    const StateBlock& b = state_.block(landmarks_.at(id));
    Mat23 J_d;
    Mat2 J_p;
    const Vec2 p_new = pointToNextFrame(d, state_.segment(b.id), &J_d, &J_p);
    blocks.push_back({b.offset, 2, J_p});
    G.middleRows<2>(b.offset) = J_d;
    state_.segment(b.id) = p_new;
  }
  auto P = state_.P();
  for (const ElementJacobian& e : blocks) P.middleRows(e.offset, e.size) = e.F * P.middleRows(e.offset, e.size);
  for (const ElementJacobian& e : blocks)
    P.middleCols(e.offset, e.size) = P.middleCols(e.offset, e.size) * e.F.transpose();
  P.noalias() += G * Q_d * G.transpose();
  P = (0.5 * (P + P.transpose())).eval();
}

UpdateReport RobocentricEkfSlam::observe(const std::vector<RangeBearingObservation>& zs, const PlanarTruth*) {
  const Mat2 R = Vec2(options_.sigma_range * options_.sigma_range,
                      options_.sigma_bearing * options_.sigma_bearing)
                     .asDiagonal();
  const Vec3 origin = Vec3::Zero();
  std::vector<Measurement> batch;
  last_H_.clear();
  for (const RangeBearingObservation& o : zs) {
    if (o.landmark < 0) throw std::invalid_argument("RobocentricEkfSlam::observe: landmark id must be >= 0");
    auto it = landmarks_.find(o.landmark);
    if (it == landmarks_.end()) {
      Mat2 J_pL_z;
      const Vec2 p = landmarkFromRangeBearing(origin, o.z, nullptr, &J_pL_z);
      landmarks_.emplace(o.landmark, state_.addBlockFrom(1, p, {}, J_pL_z * R * J_pL_z.transpose()));
      landmark_order_.push_back(o.landmark);
      continue;
    }
    Mat2 H_L;
    const Vec2 z_pred = rangeBearing(origin, state_.segment(it->second), nullptr, &H_L);
    Measurement m;
    m.innovation = rangeBearingInnovation(o.z, z_pred);
    m.R = R;
    m.H = {{it->second, 0, H_L}};
    m.tag = o.landmark;
    batch.push_back(std::move(m));
    last_H_.push_back({o.landmark, Mat23::Zero(), H_L});
  }
  UpdateReport rep;
  if (!batch.empty()) {
    rep = ekfUpdate(state_, batch, UpdateOptions{});
    auto x = state_.segment(world_);
    x(2) = wrapAngle(x(2));
  }
  return rep;
}

}  // namespace slam
