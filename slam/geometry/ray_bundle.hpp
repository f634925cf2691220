// Are n uncertain rays consistent with one static point? The maximum-likelihood point of
// independent Plücker rays and the sum of its point-on-line statistics, chi-square with
// 2n - 3 degrees of freedom when the rays do meet in a point. Derivation: docs/projective.md.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "slam/geometry/projective.hpp"

namespace slam {

/// Options of intersectRays.
struct RayBundleOptions {
  int max_iterations = 10;     ///< Gauss-Newton iterations after the linear start; typical 10
  double tolerance = 1e-10;    ///< stop when |step| <= tolerance (|p| + sqrt(trace cov)) (relative step)
  double max_condition = 1e8;  ///< largest accepted condition number of the normal matrix
};

/// Result of intersectRays.
struct RayBundleResult {
  bool ok = false;     ///< false: too few rays, no finite intersection, poor conditioning, a
                       ///< singular ray covariance or no convergence (see `reason`)
  std::string reason;  ///< why ok is false; empty when ok
  Vec3 p_w = Vec3::Constant(NAN);  ///< ML point in the world [m]
  Mat3 cov = Mat3::Constant(NAN);  ///< its covariance, the inverse normal matrix [m^2]
  double T = NAN;                  ///< sum over rays of the point-on-line statistics at p_w
  int dof = 0;                     ///< 2n - 3 for n rays
  double condition = NAN;          ///< condition number of the normal matrix (at p_w)
  int iterations = 0;              ///< Gauss-Newton iterations done
};

/// ML intersection of independent uncertain rays (each L_i with covariance Σ_Li). Starts
/// from the Euclidean least-squares point closest to all lines, then Gauss-Newton on
/// X = [p ; 1] minimising sum_i d_i^T W_i d_i with d_i = Γ̄(L_i)^T X and W_i the rank-2
/// truncated pseudo-inverse of Σ_di = J_di_Li Σ_Li J_di_Li^T (the point has no prior, so
/// Σ_X = 0), re-evaluated at each iterate. Needs n >= 2.
RayBundleResult intersectRays(const std::vector<UncertainLine>& rays, const RayBundleOptions& o = {});

}  // namespace slam

namespace slam {

/// intersectRays for rays whose errors are correlated, e.g. viewing rays from camera poses of
/// one SLAM filter (whose errors at nearby frames are nearly the same): lines[i] are the rays'
/// Plücker coordinates and cov (6n x 6n) their joint covariance. The residuals of all rays are
/// stacked, d = [d_1; ...; d_n] (4n), and weighted with the rank-2n truncated pseudo-inverse
/// of their joint covariance; T ~ chi-square(2n - 3) as before. With a block-diagonal cov it
/// equals intersectRays. docs/classification.md, "Correlated rays".
RayBundleResult intersectCorrelatedRays(const std::vector<Vec6>& lines, const Eigen::MatrixXd& cov,
                                        const RayBundleOptions& o = {});

}  // namespace slam
