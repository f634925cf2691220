#pragma once
// Monte Carlo consistency of the planar SLAM filters on Huang's circles and on Bailey's loop:
// per scored step, the average over runs of the robot-pose NEES (3 dof, error [p_true - p_est ;
// wrap(phi_true - phi_est)], the NEES convention of DESIGN.md in the plane), its two-sided 95%
// chi-square band, the landmarks' average NEES (2 dof), the RMSE of position and heading, and
// the filters' own heading sigma (for the study of docs/planar-slam.md, section 13).

#include <cstdint>
#include <string>
#include <vector>

#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/fastslam.hpp"
#include "slam/planar/huang_circle.hpp"
#include "slam/planar/planar_ekf_slam.hpp"

namespace slam {

struct PlanarMonteCarloOptions {
  int runs = 50;               ///< Monte Carlo runs (N), >= 1
  std::uint64_t seed = 1;      ///< scenario seed: landmarks and every run's noise streams
  double band_probability = 0.95;  ///< two-sided probability of the ANEES band
};

/// Robot-pose NEES of one estimate: e^T P^-1 e with e = [p_true - p ; wrap(phi_true - phi)];
/// NaN when P is not positive definite (e.g. the rank-2 covariance after the first step from
/// a known start, before a second heading has spread it).
double planarPoseNees(const Vec3& x_true, const Vec3& x_est, const Mat3& P);

struct PlanarMonteCarloResult {
  Linearisation linearisation = Linearisation::Standard;  ///< (Standard for the robocentric EKF)
  std::string estimator;    ///< estimator type name ("ekf_slam", ..., "robocentric_ekf")
  int runs = 0;
  /// Per step k = 0..steps (after the update at k): mean over runs of the pose NEES; NaN at
  /// steps where some run's NEES is undefined (they are left out of the summaries below).
  std::vector<double> anees;
  /// Per step: mean over runs and over the landmarks in the map of the 2-dof landmark NEES
  /// (NaN before any landmark is mapped).
  std::vector<double> landmark_anees;
  std::vector<double> rmse_position;  ///< per step, sqrt(mean |p_true - p|^2) [m]
  std::vector<double> rmse_heading;   ///< per step, sqrt(mean wrap(dphi)^2) [rad]
  /// Per step, the mean over runs of the filter's heading standard deviation sqrt(P_phiphi) [rad].
  std::vector<double> heading_sigma;
  /// Per step, the time of the scored step [s] (Huang: k dt; Bailey: the observation times).
  std::vector<double> time;
  double band_low = 0.0;    ///< chi2_{3N}((1 - p) / 2) / N
  double band_high = 0.0;   ///< chi2_{3N}((1 + p) / 2) / N
  int defined_steps = 0;    ///< steps with a defined ANEES
  double fraction_in_band = 0.0;  ///< of the defined steps, ANEES inside [band_low, band_high]
  double fraction_above = 0.0;    ///< of the defined steps, ANEES above band_high
  double mean_anees = 0.0;        ///< mean of the defined ANEES over steps
  double mean_rmse_position = 0.0;  ///< mean over steps [m]
  double mean_rmse_heading = 0.0;   ///< mean over steps [rad]
  double final_landmark_anees = 0.0;  ///< landmark ANEES at the last step
};

/// Runs `options.runs` runs of the configuration with one filter per run of the given
/// linearisation; the filter starts at the true pose with zero covariance (the start defines
/// the world frame). Deterministic in (config, linearisation, options).
PlanarMonteCarloResult runHuangMonteCarlo(const HuangCircleConfig& config, Linearisation linearisation,
                                          const PlanarMonteCarloOptions& options);

/// The same harness with FastSLAM 2.0 (fastslam.hpp); each run's filter draws from
/// Rng(options.seed, run, "planar/fastslam"). filter: particles and resampling threshold
/// (the initial pose, its covariance and the sensor noise are set from the configuration).
PlanarMonteCarloResult runHuangMonteCarloFastSlam(const HuangCircleConfig& config, const FastSlamOptions& filter,
                                                  const PlanarMonteCarloOptions& options);

/// Bailey's loop (bailey_loop.hpp): the filter propagates at every control step and is scored
/// after every observation (every observe_every control steps; the first, at the known start,
/// has a zero covariance and is left out of the summaries).
PlanarMonteCarloResult runBaileyMonteCarlo(const BaileyLoopConfig& config, Linearisation linearisation,
                                           const PlanarMonteCarloOptions& options);
PlanarMonteCarloResult runBaileyMonteCarloFastSlam(const BaileyLoopConfig& config, const FastSlamOptions& filter,
                                                   const PlanarMonteCarloOptions& options);

/// The scored steps grouped by a per-step key (e.g. heading_sigma or rmse_heading) into the
/// bins [edges[b], edges[b+1]): per bin the number of steps with a defined ANEES, their mean
/// ANEES, and the fractions inside and above the band.
struct PlanarAneesBin {
  double low = 0.0, high = 0.0;  ///< the bin's key interval
  int steps = 0;
  double mean_anees = 0.0;
  double fraction_in_band = 0.0;
  double fraction_above = 0.0;
};
std::vector<PlanarAneesBin> binAnees(const PlanarMonteCarloResult& result, const std::vector<double>& key,
                                     const std::vector<double>& edges);

/// The same harness with the robocentric EKF (robocentric_ekf_slam.hpp); its pose and
/// landmarks are mapped to the world frame before they are scored.
PlanarMonteCarloResult runHuangMonteCarloRobocentric(const HuangCircleConfig& config,
                                                     const PlanarMonteCarloOptions& options);

}  // namespace slam
