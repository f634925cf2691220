#include "slam/planar/planar_monte_carlo.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "slam/planar/robocentric_ekf_slam.hpp"
#include "slam/util/chi_square.hpp"

namespace slam {

double planarPoseNees(const Vec3& x_true, const Vec3& x_est, const Mat3& P) {
  const Vec3 e(x_true(0) - x_est(0), x_true(1) - x_est(1), wrapAngle(x_true(2) - x_est(2)));
  const Eigen::LLT<Mat3> llt(P);
  if (llt.info() != Eigen::Success) return NAN;
  return e.dot(llt.solve(e));
}

namespace {

void validate(const PlanarMonteCarloOptions& options) {
  if (options.runs < 1) throw std::invalid_argument("PlanarMonteCarloOptions.runs: expected >= 1");
  if (!(options.band_probability > 0.0 && options.band_probability < 1.0))
    throw std::invalid_argument("PlanarMonteCarloOptions.band_probability: expected in (0, 1)");
}

// Sums over runs per scored step, and the summaries of PlanarMonteCarloResult.
class Accumulator {
 public:
  explicit Accumulator(int K)
      : nees_(K, 0.0), lm_(K, 0.0), pos_sq_(K, 0.0), head_sq_(K, 0.0), sigma_(K, 0.0), time_(K, 0.0),
        lm_count_(K, 0), defined_(K, true) {}

  // One filter's estimate at scored step k against the truth (any planar filter type: pose,
  // poseCovariance, landmarkIds, landmark, landmarkCovariance).
  template <class Filter>
  void add(int k, double t, const Filter& filter, const Vec3& xt, const std::vector<Vec2>& true_landmarks) {
    const Vec3 x = filter.pose();
    const Mat3 P = filter.poseCovariance();
    const double nees = planarPoseNees(xt, x, P);
    if (std::isnan(nees)) defined_[k] = false;
    else nees_[k] += nees;
    pos_sq_[k] += (xt.head<2>() - x.head<2>()).squaredNorm();
    const double dphi = wrapAngle(xt(2) - x(2));
    head_sq_[k] += dphi * dphi;
    sigma_[k] += std::sqrt(std::max(P(2, 2), 0.0));
    time_[k] = t;
    for (int id : filter.landmarkIds()) {
      const Vec2 e = true_landmarks[static_cast<std::size_t>(id)] - filter.landmark(id);
      const Eigen::LLT<Mat2> llt(filter.landmarkCovariance(id));
      if (llt.info() != Eigen::Success) continue;
      lm_[k] += e.dot(llt.solve(e));
      ++lm_count_[k];
    }
  }

  PlanarMonteCarloResult finish(const PlanarMonteCarloOptions& options) const {
    const int K = static_cast<int>(nees_.size());
    const int N = options.runs;
    PlanarMonteCarloResult r;
    r.runs = N;
    const double tail = 0.5 * (1.0 - options.band_probability);
    r.band_low = chiSquareQuantile(tail, 3 * N) / N;
    r.band_high = chiSquareQuantile(1.0 - tail, 3 * N) / N;
    r.anees.resize(K);
    r.landmark_anees.resize(K);
    r.rmse_position.resize(K);
    r.rmse_heading.resize(K);
    r.heading_sigma.resize(K);
    r.time = time_;
    int in_band = 0, above = 0;
    double sum_anees = 0.0, sum_pos = 0.0, sum_head = 0.0;
    for (int k = 0; k < K; ++k) {
      r.anees[k] = defined_[k] ? nees_[k] / N : NAN;
      r.landmark_anees[k] = lm_count_[k] > 0 ? lm_[k] / lm_count_[k] : NAN;
      r.rmse_position[k] = std::sqrt(pos_sq_[k] / N);
      r.rmse_heading[k] = std::sqrt(head_sq_[k] / N);
      r.heading_sigma[k] = sigma_[k] / N;
      sum_pos += r.rmse_position[k];
      sum_head += r.rmse_heading[k];
      if (!defined_[k]) continue;
      ++r.defined_steps;
      sum_anees += r.anees[k];
      if (r.anees[k] >= r.band_low && r.anees[k] <= r.band_high) ++in_band;
      if (r.anees[k] > r.band_high) ++above;
    }
    if (r.defined_steps > 0) {
      r.fraction_in_band = static_cast<double>(in_band) / r.defined_steps;
      r.fraction_above = static_cast<double>(above) / r.defined_steps;
      r.mean_anees = sum_anees / r.defined_steps;
    }
    r.mean_rmse_position = sum_pos / K;
    r.mean_rmse_heading = sum_head / K;
    r.final_landmark_anees = r.landmark_anees[K - 1];
    return r;
  }

 private:
  std::vector<double> nees_, lm_, pos_sq_, head_sq_, sigma_, time_;
  std::vector<int> lm_count_;
  std::vector<bool> defined_;
};

// Huang's circles: one propagation and one (possibly empty) observation per step, every step
// scored. make(truth, run) builds a run's filter at the true start.
template <class Make>
PlanarMonteCarloResult runHuang(const HuangCircleConfig& config, const PlanarMonteCarloOptions& options, Make make) {
  validate(config);
  validate(options);
  const int K = config.steps + 1;
  Accumulator acc(K);
  for (int run = 0; run < options.runs; ++run) {
    HuangCircleRun sim(config, options.seed, static_cast<std::uint64_t>(run));
    PlanarTruth truth = sim.truth();
    auto filter = make(truth, run);
    for (int k = 0; k < K; ++k) {
      if (k > 0) {
        const PlanarOdometry odo = sim.advance();
        truth = sim.truth();
        filter.propagate(odo.d, odo.cov, &truth);
      }
      filter.observe(sim.observe(), &truth);
      acc.add(k, k * config.dt, filter, sim.truePose(), sim.landmarks());
    }
  }
  return acc.finish(options);
}

// Bailey's loop: a propagation per control step, an observation (and a score) every
// observe_every steps, starting with one at the known start.
template <class Make>
PlanarMonteCarloResult runBailey(const BaileyLoopConfig& config, const PlanarMonteCarloOptions& options, Make make) {
  validate(config);
  validate(options);
  // The truth, and so the number of scored steps, is the same in every run.
  const int K = BaileyLoopRun(config, options.seed, 0).steps() / config.observe_every + 1;
  Accumulator acc(K);
  for (int run = 0; run < options.runs; ++run) {
    BaileyLoopRun sim(config, options.seed, static_cast<std::uint64_t>(run));
    PlanarTruth truth = sim.truth();
    auto filter = make(truth, run);
    int k = 0;
    filter.observe(sim.observe(), &truth);
    acc.add(k++, 0.0, filter, sim.truePose(), sim.landmarks());
    while (k < K) {
      const PlanarOdometry odo = sim.advance();
      truth = sim.truth();
      filter.propagate(odo.d, odo.cov, &truth);
      if (!sim.observationDue()) continue;
      filter.observe(sim.observe(), &truth);
      acc.add(k++, sim.step() * config.dt, filter, sim.truePose(), sim.landmarks());
    }
  }
  return acc.finish(options);
}

template <class C>
auto ekfMaker(const C& config, Linearisation linearisation) {
  PlanarEkfOptions fo;
  fo.linearisation = linearisation;
  fo.sigma_range = config.sigma_range;
  fo.sigma_bearing = config.sigma_bearing;
  return [fo](const PlanarTruth& truth, int) mutable {
    fo.initial_pose = truth.robot;
    return PlanarEkfSlam(fo, &truth);
  };
}

template <class C>
auto fastSlamMaker(const C& config, const FastSlamOptions& filter, std::uint64_t seed) {
  FastSlamOptions fo = filter;
  fo.sigma_range = config.sigma_range;
  fo.sigma_bearing = config.sigma_bearing;
  fo.initial_covariance.setZero();
  return [fo, seed](const PlanarTruth& truth, int run) mutable {
    fo.initial_pose = truth.robot;
    return FastSlam(fo, Rng(seed, static_cast<std::uint64_t>(run), "planar/fastslam"));
  };
}

PlanarMonteCarloResult named(PlanarMonteCarloResult r, Linearisation l, const char* estimator) {
  r.linearisation = l;
  r.estimator = estimator;
  return r;
}

}  // namespace

PlanarMonteCarloResult runHuangMonteCarlo(const HuangCircleConfig& config, Linearisation linearisation,
                                          const PlanarMonteCarloOptions& options) {
  return named(runHuang(config, options, ekfMaker(config, linearisation)), linearisation,
               linearisationName(linearisation));
}

PlanarMonteCarloResult runHuangMonteCarloRobocentric(const HuangCircleConfig& config,
                                                     const PlanarMonteCarloOptions& options) {
  PlanarEkfOptions fo;
  fo.sigma_range = config.sigma_range;
  fo.sigma_bearing = config.sigma_bearing;
  const auto make = [fo](const PlanarTruth& truth, int) mutable {
    fo.initial_pose = truth.robot;
    return RobocentricEkfSlam(fo, &truth);
  };
  return named(runHuang(config, options, make), Linearisation::Standard, "robocentric_ekf");
}

PlanarMonteCarloResult runHuangMonteCarloFastSlam(const HuangCircleConfig& config, const FastSlamOptions& filter,
                                                  const PlanarMonteCarloOptions& options) {
  return named(runHuang(config, options, fastSlamMaker(config, filter, options.seed)), Linearisation::Standard,
               "fastslam");
}

PlanarMonteCarloResult runBaileyMonteCarlo(const BaileyLoopConfig& config, Linearisation linearisation,
                                           const PlanarMonteCarloOptions& options) {
  return named(runBailey(config, options, ekfMaker(config, linearisation)), linearisation,
               linearisationName(linearisation));
}

PlanarMonteCarloResult runBaileyMonteCarloFastSlam(const BaileyLoopConfig& config, const FastSlamOptions& filter,
                                                   const PlanarMonteCarloOptions& options) {
  return named(runBailey(config, options, fastSlamMaker(config, filter, options.seed)), Linearisation::Standard,
               "fastslam");
}

std::vector<PlanarAneesBin> binAnees(const PlanarMonteCarloResult& r, const std::vector<double>& key,
                                     const std::vector<double>& edges) {
  if (key.size() != r.anees.size()) throw std::invalid_argument("binAnees: key must have one value per step");
  std::vector<PlanarAneesBin> bins;
  for (std::size_t b = 0; b + 1 < edges.size(); ++b) {
    PlanarAneesBin bin;
    bin.low = edges[b];
    bin.high = edges[b + 1];
    int in = 0, above = 0;
    double sum = 0.0;
    for (std::size_t k = 0; k < key.size(); ++k) {
      if (std::isnan(r.anees[k]) || !(key[k] >= bin.low && key[k] < bin.high)) continue;
      ++bin.steps;
      sum += r.anees[k];
      if (r.anees[k] >= r.band_low && r.anees[k] <= r.band_high) ++in;
      if (r.anees[k] > r.band_high) ++above;
    }
    if (bin.steps > 0) {
      bin.mean_anees = sum / bin.steps;
      bin.fraction_in_band = static_cast<double>(in) / bin.steps;
      bin.fraction_above = static_cast<double>(above) / bin.steps;
    }
    bins.push_back(bin);
  }
  return bins;
}

}  // namespace slam
