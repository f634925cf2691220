// Shared pieces of the projective-geometry tests: Gaussian samples with a given (possibly
// singular) covariance, realistic camera poses looking at a point, and the chi-square checks
// of a sample of test statistics (mean within its 99.9 % band, tail rate at the 95 %
// quantile within the binomial 99.9 % interval).
#pragma once

#include <Eigen/Dense>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <catch2/catch.hpp>
#include <algorithm>
#include <vector>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/se3.hpp"
#include "slam/util/rng.hpp"

namespace slam_test {

/// A draw from N(0, S) for a symmetric PSD S (singular allowed): V sqrt(Λ) z.
template <int N>
Eigen::Matrix<double, N, 1> gaussian(slam::Rng& rng, const Eigen::Matrix<double, N, N>& S) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(0.5 * (S + S.transpose()));
  Eigen::Matrix<double, N, 1> z;
  for (int i = 0; i < N; ++i) z(i) = rng.normal() * std::sqrt(std::max(es.eigenvalues()(i), 0.0));
  return es.eigenvectors() * z;
}

/// A random rotation (uniform-ish, from a normalised Gaussian rotation vector's direction
/// and a uniform angle).
inline Eigen::Matrix3d randomRotation(slam::Rng& rng) {
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  axis.normalize();
  return slam::so3Exp(rng.uniform(0.0, 3.14159) * axis);
}

/// Covariance R diag(s^2) R^T with standard deviations s drawn in [s_lo, s_hi] and a random R.
inline Eigen::Matrix3d randomCov3(slam::Rng& rng, double s_lo, double s_hi) {
  const Eigen::Matrix3d R = randomRotation(rng);
  const Eigen::Vector3d s(rng.uniform(s_lo, s_hi), rng.uniform(s_lo, s_hi), rng.uniform(s_lo, s_hi));
  return R * s.cwiseAbs2().asDiagonal() * R.transpose();
}

/// Camera at c (world, z up) whose optical axis points along `forward`; x right, y down.
inline slam::SE3 lookAlong(const Eigen::Vector3d& c, const Eigen::Vector3d& forward) {
  slam::SE3 T;
  const Eigen::Vector3d z = forward.normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  T.R.col(0) = x;
  T.R.col(1) = z.cross(x);
  T.R.col(2) = z;
  T.t = c;
  return T;
}

/// Diagonal pose covariance [m^2, rad^2] in the POSE perturbation.
inline slam::Mat6 poseCov(double sigma_p, double sigma_theta) {
  slam::Mat6 P = slam::Mat6::Zero();
  P.diagonal() << Eigen::Vector3d::Constant(sigma_p * sigma_p),
      Eigen::Vector3d::Constant(sigma_theta * sigma_theta);
  return P;
}

/// Cameras around one static point, for the ray tests: f = 500 px, 640 x 480 (Pinhole's
/// defaults); camera 0 at the origin-ish, the point 3-8 m away roughly horizontally, the other
/// cameras offset from camera 0 by 0.2-1 m across the line of sight; each camera looks at the
/// point with a random off-centre turn of up to 0.25 rad per axis, so that pixels spread over
/// the image.
struct RayScene {
  Eigen::Vector3d p_w;             ///< the static point [m]
  Eigen::Vector3d across;          ///< unit normal of the plane of camera 0, camera 1 and p_w
  std::vector<slam::SE3> T_wc;     ///< true camera poses
};

inline RayScene makeRayScene(slam::Rng& rng, const slam::Pinhole& cam, int n) {
  for (;;) {
    RayScene s;
    const Eigen::Vector3d c0(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 2.0));
    const double yaw = rng.uniform(-3.14159, 3.14159);
    const Eigen::Vector3d u = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), rng.uniform(-0.2, 0.2)).normalized();
    s.p_w = c0 + rng.uniform(3.0, 8.0) * u;
    bool visible = true;
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d c = c0;
      if (i > 0) {
        Eigen::Vector3d w(rng.normal(), rng.normal(), rng.normal());
        w -= w.dot(u) * u;
        c += rng.uniform(0.2, 1.0) * w.normalized();
      }
      const Eigen::Vector3d turn(rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25));
      slam::SE3 T = lookAlong(c, s.p_w - c);
      T.R = T.R * slam::so3Exp(turn);
      visible = visible && slam::inImage(cam, slam::projectWorld(cam, T, s.p_w), 5.0);
      s.T_wc.push_back(T);
    }
    s.across = (s.T_wc.size() > 1 ? u.cross(s.T_wc[1].t - c0) : u.cross(Eigen::Vector3d::UnitZ())).normalized();
    if (visible) return s;
  }
}

/// One noisy observation of x_w from true pose T_true: the pixel with N(0, sigma_px^2 I) noise
/// and the pose estimate T_est with T_true = T_est (+) tau, tau ~ N(0, P).
inline void observe(slam::Rng& rng, const slam::Pinhole& cam, const slam::SE3& T_true,
                    const Eigen::Vector3d& x_w, double sigma_px, const slam::Mat6& P,
                    slam::SE3* T_est, Eigen::Vector2d* uv) {
  *uv = slam::projectWorld(cam, T_true, x_w) + Eigen::Vector2d(rng.normal(), rng.normal()) * sigma_px;
  *T_est = slam::posePlus(T_true, -gaussian<6>(rng, P));
}

/// Sample mean of T and the fraction above the chi2_dof 95 % quantile.
struct ChiSquareFigures {
  double mean = 0.0;
  double tail = 0.0;
  double mean_lo = 0.0, mean_hi = 0.0;  ///< 99.9 % band of the mean of N chi2_dof
  double tail_lo = 0.0, tail_hi = 0.0;  ///< 99.9 % binomial interval around 0.05
};

inline ChiSquareFigures chiSquareFigures(const std::vector<double>& T, int dof) {
  const double n = static_cast<double>(T.size());
  const boost::math::chi_squared one(dof);
  const double threshold = boost::math::quantile(one, 0.95);
  ChiSquareFigures f;
  double sum = 0.0;
  int above = 0;
  for (double t : T) {
    sum += t;
    above += t > threshold ? 1 : 0;
  }
  f.mean = sum / n;
  f.tail = above / n;
  // The sum of N independent chi2_dof is chi2_{N dof}.
  const boost::math::chi_squared all(n * dof);
  f.mean_lo = boost::math::quantile(all, 0.0005) / n;
  f.mean_hi = boost::math::quantile(all, 0.9995) / n;
  const boost::math::binomial_distribution<> bin(n, 0.05);
  f.tail_lo = boost::math::quantile(bin, 0.0005) / n;
  f.tail_hi = boost::math::quantile(bin, 0.9995) / n;
  return f;
}

/// CHECKs that T looks like a sample of chi2_dof: mean in its 99.9 % band, tail rate at the
/// 95 % quantile in its binomial 99.9 % interval.
inline void checkChiSquare(const std::vector<double>& T, int dof) {
  const ChiSquareFigures f = chiSquareFigures(T, dof);
  INFO("N = " << T.size() << ", dof " << dof << ": mean " << f.mean << " in [" << f.mean_lo << ", "
              << f.mean_hi << "], tail rate " << f.tail << " in [" << f.tail_lo << ", " << f.tail_hi
              << "]");
  CHECK(f.mean >= f.mean_lo);
  CHECK(f.mean <= f.mean_hi);
  CHECK(f.tail >= f.tail_lo);
  CHECK(f.tail <= f.tail_hi);
}

/// The q-quantile (0 <= q <= 1) of a sample, by sorting a copy (nearest rank).
inline double sampleQuantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

/// chi2_dof quantile at probability q.
inline double chiSquareQuantile(int dof, double q) {
  return boost::math::quantile(boost::math::chi_squared(dof), q);
}

}  // namespace slam_test
