#pragma once
// The observability study of bearing-only tracking (`slambot observe`): along one moving
// feature of a scenario, the singular values, numerical rank and index of the tracker's
// stacked pseudo-linear observability matrix O_k (from noise-free bearings along the truth,
// and along the tracker's own estimate), the posterior Cramér-Rao bound of its position and
// velocity, and, with Monte Carlo runs, the tracker's RMSE and ANEES against them.
// The math: docs/observability.md; the files: docs/output-formats.md.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "slam/observability/observability.hpp"

namespace sim {

/// Rank tolerance of the study for bearings of Box2D-moved targets (see ObserveOptions).
constexpr double kSimulatedTruthRankTolerance = 1e-5;

struct ObserveOptions {
  int runs = 0;      ///< Monte Carlo runs of the scenario's trackers (0: the truth-only analysis)
  int jobs = 1;      ///< worker threads for the runs; never changes the results
  int feature = -1;  ///< feature id to study; -1: the moving feature measured in the most frames of run 0
  /// The rank rule. The library's default (1e-10) is for bearings exact to double precision;
  /// a simulated target moves through Box2D, whose single-precision positions (about 1e-7 m)
  /// put the noise-free O_k's smallest singular value at 1e-7 - 1e-6 after a few hundred
  /// frames, so the study counts singular values above 1e-5 of the largest
  /// (docs/observability.md, "Tolerance for simulated truth").
  slam::ObservabilityOptions observability{kSimulatedTruthRankTolerance};
  std::function<void(int done, int total)> progress;  ///< runs done, may be empty
};

/// One frame of the study.
struct ObserveFrame {
  int frame = 0;
  double t = 0.0;
  bool visible = false;   ///< the feature is measured (not an outlier) in this frame of run 0
  int bearings = 0;       ///< noise-free bearings stacked so far, from its first sighting
  slam::ObservabilityReport truth;      ///< O_k along the truth
  bool estimated = false;               ///< run 0's tracker exists: `estimate` is filled
  slam::ObservabilityReport estimate;   ///< O_k from run 0's estimated bearings and the ego-motion it used
  double pcrb_position = NAN;  ///< sqrt(trace) of the bound's position block [m]
  double pcrb_velocity = NAN;  ///< and of its velocity block [m/s]
  int runs_scored = 0;         ///< runs whose tracker has a finite estimate at this frame
  double rmse_position = NAN, rmse_velocity = NAN;  ///< over those runs [m], [m/s]
  double anees = NAN, anees_lower = NAN, anees_upper = NAN;  ///< 6 dof, two-sided 95% band for runs_scored
};

struct ObserveResult {
  int feature = -1;
  int object = -1;            ///< the moving object the feature lies on
  int runs = 0;
  double rank_tolerance = 0.0;  ///< the rule used
  std::vector<ObserveFrame> frames;
  /// Time to converge, per run (frames from the tracker's creation until its world position
  /// sd, sqrt(trace P_p), first falls below kConvergedRatio of its true distance to the
  /// camera; -1 if it never does), in run order.
  std::vector<int> converge_frames;
};

/// The convergence criterion of ObserveResult::converge_frames (as for map features).
constexpr double kConvergedRatio = 0.1;

/// Thrown when the scenario has nothing to observe (no trackers configured, no moving
/// feature, the asked feature is not a moving feature or never seen); the message says which.
struct ObserveError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

ObserveResult observeScenario(const Scenario& scenario, const ObserveOptions& options);

/// Figures of the whole track: rank range over frames with at least 4 bearings, final
/// index, final errors and bound, efficiency (bound^2 / MSE at the last scored frame),
/// ANEES fraction inside its band from the 10th frame of the track on.
nlohmann::json observeSummary(const Scenario& scenario, const ObserveResult& r);

/// observe.csv (one row per frame) and observe_summary.json in `dir` (atomically, as one
/// staged folder); refuses an existing folder unless overwrite.
void writeObserveDirectory(const Scenario& scenario, const ObserveResult& r, const std::string& dir, bool overwrite);

/// observe.csv's header.
const std::vector<std::string>& observeColumns();

}  // namespace sim
