#include "slam/planar/fastslam.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "slam/planar/range_bearing.hpp"

namespace slam {

namespace {

// A matrix A with A A^T = Sigma for a symmetric positive semi-definite Sigma, from its
// eigen-decomposition (the motion covariance of a step is rank 2, so Cholesky would fail);
// eigenvalues below zero by rounding are taken as zero.
Mat3 sqrtPsd(const Mat3& Sigma) {
  const Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (Sigma + Sigma.transpose()));
  const Vec3 s = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * s.asDiagonal();
}

// log N(nu; 0, S) of a 2-vector; -inf when S is not positive definite.
double logGaussian(const Vec2& nu, const Mat2& S) {
  const Eigen::LLT<Mat2> llt(S);
  if (llt.info() != Eigen::Success) return -INFINITY;
  const Mat2 L = llt.matrixL();
  const double log_det = 2.0 * (std::log(L(0, 0)) + std::log(L(1, 1)));
  return -0.5 * nu.dot(llt.solve(nu)) - 0.5 * log_det - std::log(2.0 * M_PI);
}

}  // namespace

FastSlamProposal fastSlamProposal(const Vec3& prior_mean, const Mat3& prior_cov, const std::vector<Vec2>& z,
                                  const std::vector<const FastSlamLandmark*>& landmarks, const Mat2& R) {
  FastSlamProposal p;
  p.mean = prior_mean;
  p.cov = prior_cov;
  for (std::size_t j = 0; j < z.size(); ++j) {
    const FastSlamLandmark& l = *landmarks[j];
    Mat23 H_x;
    Mat2 H_l;
    const Vec2 nu = rangeBearingInnovation(z[j], rangeBearing(p.mean, l.mean, &H_x, &H_l));
    const Mat2 S_l = H_l * l.cov * H_l.transpose() + R;  // the landmark marginalised
    const Mat2 S = H_x * p.cov * H_x.transpose() + S_l;
    p.log_likelihood += logGaussian(nu, S);
    const Eigen::LLT<Mat2> llt(S);
    if (llt.info() != Eigen::Success) continue;
    const Mat23 KT = llt.solve(H_x * p.cov);  // K^T = S^-1 H_x Sigma
    const Eigen::Matrix<double, 3, 2> K = KT.transpose();
    p.mean += K * nu;
    p.mean(2) = wrapAngle(p.mean(2));
    // Joseph form: symmetric and positive semi-definite whatever the rounding.
    const Mat3 IKH = Mat3::Identity() - K * H_x;
    p.cov = IKH * p.cov * IKH.transpose() + K * S_l * K.transpose();
    p.cov = 0.5 * (p.cov + p.cov.transpose());
  }
  return p;
}

FastSlam::FastSlam(const FastSlamOptions& options, Rng rng, const PlanarTruth*) : options_(options), rng_(rng) {
  if (options.particles < 1) throw std::invalid_argument("FastSlamOptions.particles: expected >= 1");
  if (!(options.sigma_range > 0.0) || !(options.sigma_bearing > 0.0))
    throw std::invalid_argument("FastSlamOptions: sigma_range and sigma_bearing must be > 0");
  if (!(options.resample_threshold > 0.0 && options.resample_threshold <= 1.0))
    throw std::invalid_argument("FastSlamOptions.resample_threshold: expected in (0, 1]");
  if (!options.initial_pose.allFinite() || !options.initial_covariance.allFinite())
    throw std::invalid_argument("FastSlamOptions: initial_pose and initial_covariance must be finite");
  if ((options.initial_covariance - options.initial_covariance.transpose()).cwiseAbs().maxCoeff() > 1e-12 ||
      Eigen::SelfAdjointEigenSolver<Mat3>(options.initial_covariance).eigenvalues().minCoeff() < -1e-12)
    throw std::invalid_argument("FastSlamOptions.initial_covariance: expected symmetric positive semi-definite");
  R_ = Vec2(options.sigma_range * options.sigma_range, options.sigma_bearing * options.sigma_bearing).asDiagonal();
  const Mat3 A = sqrtPsd(options.initial_covariance);
  particles_.resize(static_cast<std::size_t>(options.particles));
  for (FastSlamParticle& p : particles_) {
    const Vec3 n(rng_.normal(), rng_.normal(), rng_.normal());
    p.pose = options.initial_pose + A * n;
    p.pose(2) = wrapAngle(p.pose(2));
    p.weight = 1.0 / options.particles;
  }
}

void FastSlam::propagate(const Vec3& d, const Mat3& Q_d, const PlanarTruth*) {
  for (FastSlamParticle& p : particles_) {
    Mat3 F, G;
    p.pose = odometryMotion(p.pose, d, &F, &G);
    p.pose_cov = F * p.pose_cov * F.transpose() + G * Q_d * G.transpose();
    p.pose_cov = 0.5 * (p.pose_cov + p.pose_cov.transpose());
  }
}

FastSlamUpdateReport FastSlam::observe(const std::vector<RangeBearingObservation>& zs, const PlanarTruth*) {
  FastSlamUpdateReport rep;
  // Known observations first (they shape the proposal), new landmarks after (they are
  // initialised at the sampled pose and carry no information about it).
  std::vector<int> known_slots;
  std::vector<Vec2> known_z, new_z;
  std::vector<int> new_ids;
  for (const RangeBearingObservation& o : zs) {
    if (o.landmark < 0) throw std::invalid_argument("FastSlam::observe: landmark id must be >= 0");
    auto it = slot_.find(o.landmark);
    if (it != slot_.end()) {
      known_slots.push_back(it->second);
      known_z.push_back(o.z);
    } else {
      for (int id : new_ids)
        if (id == o.landmark) throw std::invalid_argument("FastSlam::observe: landmark observed twice in one call");
      new_ids.push_back(o.landmark);
      new_z.push_back(o.z);
    }
  }
  rep.updated = static_cast<int>(known_z.size());
  rep.initialised = static_cast<int>(new_z.size());

  std::vector<double> log_lik(particles_.size(), 0.0);
  std::vector<const FastSlamLandmark*> lms(known_slots.size());
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    FastSlamParticle& p = particles_[i];
    for (std::size_t j = 0; j < known_slots.size(); ++j) lms[j] = &p.map[static_cast<std::size_t>(known_slots[j])];
    const FastSlamProposal prop = fastSlamProposal(p.pose, p.pose_cov, known_z, lms, R_);
    log_lik[i] = prop.log_likelihood;
    const Vec3 n(rng_.normal(), rng_.normal(), rng_.normal());
    p.pose = prop.mean + sqrtPsd(prop.cov) * n;
    p.pose(2) = wrapAngle(p.pose(2));
    p.pose_cov.setZero();
    // Each observed landmark's EKF at the sampled pose (the pose is now known to the particle).
    for (std::size_t j = 0; j < known_slots.size(); ++j) {
      FastSlamLandmark& l = p.map[static_cast<std::size_t>(known_slots[j])];
      Mat2 H;
      const Vec2 nu = rangeBearingInnovation(known_z[j], rangeBearing(p.pose, l.mean, nullptr, &H));
      const Mat2 S = H * l.cov * H.transpose() + R_;
      const Eigen::LLT<Mat2> llt(S);
      if (llt.info() != Eigen::Success) continue;
      const Mat2 K = llt.solve(H * l.cov).transpose();
      l.mean += K * nu;
      const Mat2 IKH = Mat2::Identity() - K * H;
      l.cov = IKH * l.cov * IKH.transpose() + K * R_ * K.transpose();
      l.cov = 0.5 * (l.cov + l.cov.transpose());
    }
    for (const Vec2& z : new_z) {
      Mat2 J_l_z;
      FastSlamLandmark l;
      l.mean = landmarkFromRangeBearing(p.pose, z, nullptr, &J_l_z);
      l.cov = J_l_z * R_ * J_l_z.transpose();
      p.map.push_back(l);
    }
  }
  for (std::size_t j = 0; j < new_ids.size(); ++j) {
    slot_.emplace(new_ids[j], static_cast<int>(landmark_order_.size()));
    landmark_order_.push_back(new_ids[j]);
  }

  // Weights: w_i <- w_i p(z | particle i), normalised in the log domain (the largest factor
  // is divided out first, so no likelihood underflows to a zero sum).
  double ess = 0.0;
  if (!known_z.empty()) {
    double max_log = -INFINITY;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      log_lik[i] += std::log(particles_[i].weight);
      max_log = std::max(max_log, log_lik[i]);
    }
    double sum = 0.0;
    for (std::size_t i = 0; i < particles_.size(); ++i) {
      particles_[i].weight = std::isfinite(max_log) ? std::exp(log_lik[i] - max_log) : 1.0;
      sum += particles_[i].weight;
    }
    for (FastSlamParticle& p : particles_) p.weight /= sum;
  }
  for (const FastSlamParticle& p : particles_) ess += p.weight * p.weight;
  rep.effective_sample_size = 1.0 / ess;
  if (!known_z.empty() && rep.effective_sample_size < options_.resample_threshold * options_.particles) {
    resampleSystematic();
    rep.resampled = true;
  }
  return rep;
}

void FastSlam::resampleSystematic() {
  // Systematic resampling: one uniform offset u in [0, 1/N), then the particles whose
  // cumulative weight interval holds u + j/N, j = 0..N-1 (Kitagawa 1996; variance no larger
  // than multinomial's, O(N) draws of one number).
  const std::size_t N = particles_.size();
  std::vector<FastSlamParticle> next;
  next.reserve(N);
  const double u0 = rng_.uniform() / static_cast<double>(N);
  double cumulative = particles_[0].weight;
  std::size_t i = 0;
  for (std::size_t j = 0; j < N; ++j) {
    const double u = u0 + static_cast<double>(j) / static_cast<double>(N);
    while (u > cumulative && i + 1 < N) cumulative += particles_[++i].weight;
    next.push_back(particles_[i]);
    next.back().weight = 1.0 / static_cast<double>(N);
  }
  particles_ = std::move(next);
  ++resamplings_;
}

Vec3 FastSlam::pose() const {
  std::size_t best = 0;
  for (std::size_t i = 1; i < particles_.size(); ++i)
    if (particles_[i].weight > particles_[best].weight) best = i;
  const double ref = particles_[best].pose(2);
  Vec3 m = Vec3::Zero();
  double dphi = 0.0;
  for (const FastSlamParticle& p : particles_) {
    m.head<2>() += p.weight * p.pose.head<2>();
    dphi += p.weight * wrapAngle(p.pose(2) - ref);
  }
  m(2) = wrapAngle(ref + dphi);
  return m;
}

Mat3 FastSlam::poseCovariance() const {
  const Vec3 m = pose();
  Mat3 P = Mat3::Zero();
  for (const FastSlamParticle& p : particles_) {
    const Vec3 e(p.pose(0) - m(0), p.pose(1) - m(1), wrapAngle(p.pose(2) - m(2)));
    P += p.weight * (e * e.transpose() + p.pose_cov);
  }
  return 0.5 * (P + P.transpose());
}

Vec2 FastSlam::landmark(int id) const {
  const std::size_t s = static_cast<std::size_t>(slot_.at(id));
  Vec2 m = Vec2::Zero();
  for (const FastSlamParticle& p : particles_) m += p.weight * p.map[s].mean;
  return m;
}

Mat2 FastSlam::landmarkCovariance(int id) const {
  const std::size_t s = static_cast<std::size_t>(slot_.at(id));
  const Vec2 m = landmark(id);
  Mat2 P = Mat2::Zero();
  for (const FastSlamParticle& p : particles_) {
    const Vec2 e = p.map[s].mean - m;
    P += p.weight * (p.map[s].cov + e * e.transpose());
  }
  return 0.5 * (P + P.transpose());
}

}  // namespace slam
