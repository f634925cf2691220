// Ray, depth hypotheses and their conversion for the delayed initialisation; equations in
// docs/landmarks.md, section 7.
#include "slam/landmarks/particle_depth.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "slam/landmarks/camera_ray.hpp"
#include "slam/landmarks/xyz_point.hpp"

namespace slam {

Ray6 viewingRay(const Pinhole& cam, const CameraPoseQ& T, const Eigen::Vector2d& uv,
                Eigen::Matrix<double, 6, 7>* J_ray_cam, Eigen::Matrix<double, 6, 2>* J_ray_uv) {
  Eigen::Matrix<double, 3, 2> J_d_uv;
  const Vec3 d = backProject(cam, uv, &J_d_uv);
  const double n = d.norm();
  const Vec3 dn = d / n;
  Eigen::Matrix<double, 3, 4> J_h_q;
  Mat3 R_wc;
  const Vec3 h = landmark_detail::worldRay(T.q_wc, dn, &J_h_q, &R_wc);
  Ray6 ray;
  ray << T.r_wc, h;
  if (J_ray_cam) {
    J_ray_cam->setZero();
    J_ray_cam->block<3, 3>(0, 0).setIdentity();
    J_ray_cam->block<3, 4>(3, 3) = J_h_q;
  }
  if (J_ray_uv) {
    const Mat3 J_dn_d = (Mat3::Identity() - dn * dn.transpose()) / n;
    J_ray_uv->topRows<3>().setZero();
    J_ray_uv->bottomRows<3>() = R_wc * J_dn_d * J_d_uv;
  }
  return ray;
}

Eigen::Vector3d rayPoint(const Ray6& ray, double lambda, Eigen::Matrix<double, 3, 6>* J_p_ray,
                         Eigen::Vector3d* J_p_lambda) {
  if (J_p_ray) {
    J_p_ray->leftCols<3>().setIdentity();
    J_p_ray->rightCols<3>() = lambda * Mat3::Identity();
  }
  if (J_p_lambda) *J_p_lambda = ray.tail<3>();
  return ray.head<3>() + lambda * ray.tail<3>();
}

bool predictRayHypothesis(const Pinhole& cam, const CameraPoseQ& T, const Ray6& ray, double lambda,
                          LandmarkPrediction* out) {
  static const XyzModel xyz;
  Eigen::Matrix<double, 3, 6> J_p_ray;
  const Eigen::VectorXd p = rayPoint(ray, lambda, &J_p_ray);
  const bool front = xyz.predict(cam, T, p, out);
  // J_uv_x is w.r.t. the point (2 x 3) when the projection set it; chain it to the ray.
  if (out->J_uv_x.cols() == 3) out->J_uv_x = Eigen::MatrixXd(out->J_uv_x * J_p_ray);
  return front;
}

Eigen::Vector3d rayToXyz(const Ray6& ray, double mean, double variance, Eigen::Matrix<double, 3, 6>* J_p_ray,
                         Eigen::Matrix3d* Q_p) {
  Eigen::Vector3d J_p_lambda;
  const Eigen::Vector3d p = rayPoint(ray, mean, J_p_ray, &J_p_lambda);
  if (Q_p) *Q_p = variance * J_p_lambda * J_p_lambda.transpose();
  return p;
}

DepthParticles::DepthParticles(const ParticleDepthOptions& o) : o_(o) {
  assert(o.particles >= 1 && o.min_depth > 0.0 && o.max_depth >= o.min_depth);
  const int n = o.particles;
  // Cell centres of n equal cells over [min, max]: the first and last hypotheses sit half a
  // cell inside the range, and every hypothesis stands for the same width.
  spacing_ = (o.max_depth - o.min_depth) / n;
  depth_.resize(static_cast<std::size_t>(n));
  prob_.assign(static_cast<std::size_t>(n), 1.0 / n);
  for (int i = 0; i < n; ++i) depth_[static_cast<std::size_t>(i)] = o.min_depth + (i + 0.5) * spacing_;
}

bool DepthParticles::reweight(const std::vector<double>& log_likelihood) {
  assert(log_likelihood.size() == depth_.size());
  double top = -INFINITY;
  for (double l : log_likelihood) top = std::max(top, l);
  if (!std::isfinite(top)) return false;
  double total = 0.0;
  for (std::size_t i = 0; i < prob_.size(); ++i) {
    prob_[i] *= std::exp(log_likelihood[i] - top);
    total += prob_[i];
  }
  if (!(total > 0.0)) return false;  // every surviving hypothesis at zero probability: keep the old ones
  for (double& p : prob_) p /= total;
  const double threshold = o_.prune_probability / static_cast<double>(prob_.size());
  std::size_t k = 0;
  double kept = 0.0;
  for (std::size_t i = 0; i < prob_.size(); ++i) {
    if (prob_[i] < threshold) continue;
    depth_[k] = depth_[i];
    prob_[k] = prob_[i];
    kept += prob_[i];
    ++k;
  }
  // The largest probability is at least 1/N, above the threshold whenever prune_probability
  // < 1, so at least one hypothesis survives.
  assert(k > 0);
  depth_.resize(k);
  prob_.resize(k);
  for (double& p : prob_) p /= kept;
  return true;
}

double DepthParticles::mean() const {
  double m = 0.0;
  for (std::size_t i = 0; i < prob_.size(); ++i) m += prob_[i] * depth_[i];
  return m;
}

double DepthParticles::variance() const {
  const double m = mean();
  double v = 0.0;
  for (std::size_t i = 0; i < prob_.size(); ++i) v += prob_[i] * (depth_[i] - m) * (depth_[i] - m);
  return v + spacing_ * spacing_ / 12.0;
}

}  // namespace slam
