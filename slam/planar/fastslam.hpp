#pragma once
// FastSLAM 2.0 (Montemerlo, Thrun, Koller, Wegbreit, IJCAI 2003) for the planar robot with
// range-bearing observations and known data association (estimator type `fastslam`): a set of
// weighted robot poses (particles), each with its own map of independent 2 x 2 landmark EKFs.
// The proposal includes the current observations, importance weights come from their
// likelihood, and the set is resampled (systematic) when its effective size drops.
// All randomness comes from the Rng given to the constructor. docs/planar-slam.md, section 12.

#include <Eigen/Core>
#include <unordered_map>
#include <vector>

#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/util/rng.hpp"

namespace slam {

struct FastSlamOptions {
  int particles = 100;               ///< number of particles, >= 1; typical 50-1000
  Vec3 initial_pose = Vec3::Zero();  ///< initial pose [m, m, rad]; typical: the true start
  /// Its covariance [m^2, m^2, rad^2]: the initial particles are drawn from N(initial_pose, it);
  /// zero (the pose that defines the world frame) puts every particle at initial_pose.
  Mat3 initial_covariance = Mat3::Zero();
  double sigma_range = 0.1;          ///< range noise standard deviation [m], > 0
  double sigma_bearing = 0.1;        ///< bearing noise standard deviation [rad], > 0
  /// Resample when the effective sample size 1 / sum w_i^2 falls below this fraction of the
  /// particle count; in (0, 1]; 1 resamples at every observation, typical 0.5.
  double resample_threshold = 0.5;
};

/// One landmark EKF of one particle.
struct FastSlamLandmark {
  Vec2 mean = Vec2::Zero();  ///< [m]
  Mat2 cov = Mat2::Zero();   ///< [m^2]
};

struct FastSlamParticle {
  Vec3 pose = Vec3::Zero();
  /// Covariance of the pose accumulated by propagations since the last observe() (each
  /// particle's pose is a Gaussian between observations; the proposal samples it): zero after
  /// observe().
  Mat3 pose_cov = Mat3::Zero();
  double weight = 1.0;  ///< normalised importance weight (sums to 1 over the set)
  /// The map in slot order (FastSlam::landmarkIds()); copied whole when a particle is
  /// duplicated by resampling (O(landmarks) per particle, not a shared tree).
  std::vector<FastSlamLandmark> map;
};

/// What one observe() did.
struct FastSlamUpdateReport {
  int updated = 0;           ///< observations of landmarks already mapped
  int initialised = 0;       ///< new landmarks
  double effective_sample_size = 0.0;  ///< 1 / sum w_i^2 after weighting, before any resampling
  bool resampled = false;
};

/// The proposal of one particle (Montemerlo et al. 2003, section 3.1, written as sequential
/// Kalman updates so that a singular motion covariance is allowed): the pose prior N(x, Sigma)
/// is conditioned on each observation of a mapped landmark in turn, with the landmark
/// marginalised (its covariance enters the innovation covariance), and the Jacobians taken at
/// the pose mean of that moment. log_likelihood is log p(z_1..z_m | prior, map) by the chain
/// rule, sum_j log N(nu_j; 0, H_x Sigma_{j-1} H_x^T + H_l P_l H_l^T + R).
struct FastSlamProposal {
  Vec3 mean = Vec3::Zero();
  Mat3 cov = Mat3::Zero();
  double log_likelihood = 0.0;
};
FastSlamProposal fastSlamProposal(const Vec3& prior_mean, const Mat3& prior_cov,
                                  const std::vector<Vec2>& z, const std::vector<const FastSlamLandmark*>& landmarks,
                                  const Mat2& R);

class FastSlam {
 public:
  /// Throws std::invalid_argument on bad options. rng: the filter's own stream (typical
  /// Rng(seed, run, "planar/fastslam")); the initial draw, the proposal samples and the
  /// resampling all come from it, so a run reproduces bit for bit. truth: ignored (the
  /// signature of the planar filters).
  FastSlam(const FastSlamOptions& options, Rng rng, const PlanarTruth* truth = nullptr);

  /// Every particle's pose Gaussian moves through odometryMotion with the increment d of
  /// covariance Q_d (rank 2 allowed): x <- f(x, d), Sigma <- F Sigma F^T + G Q_d G^T.
  void propagate(const Vec3& d, const Mat3& Q_d, const PlanarTruth* truth = nullptr);

  /// Per particle: the proposal from the observations of mapped landmarks, one pose sampled from
  /// it, the weight multiplied by the observations' likelihood, each observed landmark's EKF
  /// updated at the sampled pose and new landmarks initialised from it. Then the weights are
  /// normalised and the set resampled if its effective size is below the threshold.
  FastSlamUpdateReport observe(const std::vector<RangeBearingObservation>& z, const PlanarTruth* truth = nullptr);

  /// Weighted mean pose; the heading is the weighted mean of the headings' differences from
  /// the heaviest particle's, wrapped (no jump at +-pi).
  Vec3 pose() const;
  /// Weighted covariance of the particle set in the convention of planarPoseNees:
  /// sum_i w_i (e_i e_i^T + Sigma_i), e_i = [p_i - p ; wrap(phi_i - phi)] (Sigma_i = 0 after
  /// observe(), so then it is the weighted sample covariance).
  Mat3 poseCovariance() const;
  bool hasLandmark(int id) const { return slot_.count(id) > 0; }
  /// The particle mixture's mean and covariance of a landmark: sum w_i m_i and
  /// sum w_i (P_i + (m_i - m)(m_i - m)^T).
  Vec2 landmark(int id) const;
  Mat2 landmarkCovariance(int id) const;
  const std::vector<int>& landmarkIds() const { return landmark_order_; }
  const std::vector<FastSlamParticle>& particles() const { return particles_; }
  int resamplings() const { return resamplings_; }

 private:
  void resampleSystematic();

  FastSlamOptions options_;
  Rng rng_;
  Mat2 R_ = Mat2::Identity();
  std::vector<FastSlamParticle> particles_;
  std::unordered_map<int, int> slot_;  // landmark id -> slot in every particle's map
  std::vector<int> landmark_order_;
  int resamplings_ = 0;
};

}  // namespace slam
