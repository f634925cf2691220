#pragma once
// Davison's delayed feature initialisation (MonoSLAM, PAMI 2007, sec. 3.5; SceneLib): a new
// feature is a semi-infinite ray [r0 ; h] from the camera centre it was first seen from, and
// its distance along the ray a discrete set of weighted hypotheses that later measurements
// reweight, until the distribution is narrow enough to become a Gaussian XYZ point. This file
// holds the math: the ray and its Jacobians, the pixel of one depth hypothesis, the particle
// set, and the conversion. docs/landmarks.md, section 7.

#include <Eigen/Core>
#include <vector>

#include "slam/geometry/pinhole.hpp"
#include "slam/landmarks/landmark_model.hpp"

namespace slam {

/// Settings of the delayed initialisation (defaults: Davison's SceneLib).
struct ParticleDepthOptions {
  int particles = 100;              ///< depth hypotheses per new feature; typical 50-200
  double min_depth = 0.5;           ///< nearest hypothesis, distance along the ray [m]
  double max_depth = 5.0;           ///< farthest hypothesis [m]; points beyond it cannot be represented
  /// A hypothesis is dropped when its probability falls below prune_probability / N (N the
  /// hypotheses left), then the rest are renormalised (SceneLib's rule).
  double prune_probability = 0.05;
  double convert_ratio = 0.3;       ///< convert to XYZ when sd / mean of the depth falls below it
  int max_failed_matches = 10;      ///< give the feature up after this many failed matches
  /// Give the feature up when it has not converted after this many match attempts (SceneLib's
  /// "erase after this many attempts", 10 there); 0: no limit (the default, the rule
  /// counts failed matches only).
  int max_attempts = 0;
};

/// A viewing ray [r0 ; h]: origin r0 (camera centre at creation, world) and unit direction h
/// (world). 6 numbers.
using Ray6 = Eigen::Matrix<double, 6, 1>;

/// The ray of pixel uv seen from camera T: r0 = r_wc, h = R(q/|q|) d / |d| with d =
/// backProject(uv). J_ray_cam (6 x 7) w.r.t. the raw (r_wc, q_wc), J_ray_uv (6 x 2).
Ray6 viewingRay(const Pinhole& cam, const CameraPoseQ& T, const Eigen::Vector2d& uv,
                Eigen::Matrix<double, 6, 7>* J_ray_cam = nullptr, Eigen::Matrix<double, 6, 2>* J_ray_uv = nullptr);

/// The point at distance lambda along the ray: p = r0 + lambda h. J_p_ray = [I, lambda I],
/// J_p_lambda = h.
Eigen::Vector3d rayPoint(const Ray6& ray, double lambda, Eigen::Matrix<double, 3, 6>* J_p_ray = nullptr,
                         Eigen::Vector3d* J_p_lambda = nullptr);

/// Pixel of the hypothesis lambda seen from camera T, with J_uv_cam (2 x 7) and J_uv_x (2 x 6,
/// w.r.t. the ray). False when the point is not in front of the camera.
bool predictRayHypothesis(const Pinhole& cam, const CameraPoseQ& T, const Ray6& ray, double lambda,
                          LandmarkPrediction* out);

/// The Gaussian XYZ point that replaces the ray once the depth distribution (mean, variance)
/// is narrow: p = r0 + mean h, P_p = J_p_ray P_ray J_p_ray^T + variance h h^T (plus the
/// cross-covariances J_p_ray P_ray*). J_p_ray (3 x 6) and the added covariance Q_p (3 x 3).
Eigen::Vector3d rayToXyz(const Ray6& ray, double mean, double variance, Eigen::Matrix<double, 3, 6>* J_p_ray,
                         Eigen::Matrix3d* Q_p);

/// The discrete depth distribution along one ray. Hypotheses start uniformly spaced over
/// [min_depth, max_depth] with equal probability; each stands for a cell of width `spacing`.
class DepthParticles {
 public:
  explicit DepthParticles(const ParticleDepthOptions& o);

  /// Multiply each hypothesis' probability by exp(log_likelihood[i]) (computed in logs, so
  /// that products of small likelihoods do not underflow), renormalise, prune hypotheses below
  /// prune_probability / N and renormalise again. -inf entries are hypotheses the measurement
  /// rules out (behind the camera). False, and nothing changed, when every entry is -inf.
  bool reweight(const std::vector<double>& log_likelihood);

  int size() const { return static_cast<int>(depth_.size()); }
  const std::vector<double>& depths() const { return depth_; }
  const std::vector<double>& probabilities() const { return prob_; }
  double spacing() const { return spacing_; }
  /// Mean depth [m].
  double mean() const;
  /// Variance of the depth [m^2]: the spread of the hypotheses plus spacing^2 / 12, the
  /// variance within a cell, so that a distribution collapsed to one hypothesis keeps the
  /// grid's resolution instead of claiming zero uncertainty.
  double variance() const;

 private:
  ParticleDepthOptions o_;
  double spacing_ = 0.0;
  std::vector<double> depth_, prob_;
};

}  // namespace slam
