#pragma once
// `slambot observe` on a planar robot scenario: the observability of the linearised EKF-SLAM
// system as the scenario's filter linearised it (slam/planar/planar_observability.hpp), over
// consecutive windows of frames of run 0: the stacked O = [H_k0 ; H_k0+1 Phi_k0 ; ...] over the
// landmarks in the state at each window's start, its smallest singular values and the dimension
// of its null space (3 for the true system; Huang et al. show 2 for the standard EKF).
// docs/planar-slam.md, section 15.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace sim {

struct PlanarObserveOptions {
  double from = 0.0;  ///< time of the first window's first scan [s]
  int window = 0;     ///< frames (scans) per window (a last, shorter one is dropped); 0: one window from `from` to the end
  double tolerance = 1e-9;  ///< relative: singular values at or below it x the largest are null
  std::uint64_t run = 0;    ///< the run whose linearisation is analysed
};

struct PlanarObserveWindow {
  int first_frame = 0, last_frame = 0;
  double t_first = 0.0, t_last = 0.0;  ///< [s]
  int landmarks = 0;                   ///< in the state at the window's start (the columns' landmarks)
  int rows = 0, columns = 0;
  int unobservable = 0;                ///< null-space dimension at the tolerance
  /// The four smallest singular values over the largest, the 4th smallest first (NaN if fewer columns).
  Eigen::Vector4d smallest = Eigen::Vector4d::Constant(NAN);
};

struct PlanarObserveResult {
  std::string estimator;
  double tolerance = 0.0;
  std::vector<PlanarObserveWindow> windows;
};

/// Throws std::invalid_argument when the scenario is not a planar one or its filter linearises
/// no joint system (fastslam). robocentric_ekf's columns are [x_W^R, landmarks in the robot frame].
PlanarObserveResult observePlanar(const Scenario& scenario, const PlanarObserveOptions& options);

nlohmann::json planarObserveSummary(const Scenario& scenario, const PlanarObserveResult& r);
/// observe.csv (one row per window) and observe_summary.json in `dir`, complete or not at all.
void writePlanarObserveDirectory(const Scenario& scenario, const PlanarObserveResult& r, const std::string& dir,
                                 bool overwrite);

}  // namespace sim
