#pragma once
// 1-point RANSAC for the EKF update (Civera, Grasa, Davison, Montiel, "1-Point RANSAC for
// Extended Kalman Filtering", J. Field Robotics 27(5), 2010). The filter's prior is what makes
// one measurement enough for a hypothesis: each hypothesis is the state updated by one
// measurement (mean only); its support are the measurements its prediction explains within a
// pixel threshold. The largest support (the low-innovation inliers) is fused by a full EKF
// update; every other candidate is then predicted again from the updated state and fused if
// it passes a chi-square test there (rescue of the high-innovation inliers). docs/ekf.md,
// "1-point RANSAC".
// Cost: per hypothesis O(n b) for its correction (b: columns of one measurement's Jacobian) and
// one prediction per candidate; then two EKF updates (O(n^2 m)).

#include <cstdint>
#include <functional>
#include <vector>

#include "slam/ekf/ekf_state.hpp"
#include "slam/ekf/ekf_update.hpp"
#include "slam/util/rng.hpp"

namespace slam {

struct OnePointRansacOptions {
  /// Support of a hypothesis: candidates whose residual z - h(x_hyp) is at most this long [px].
  /// Civera et al. use a threshold of the order of the pixel noise; typical 2 for sd 1 px.
  double inlier_threshold = 2.0;
  /// Probability p that at least one hypothesis is drawn from an inlier; with inlier ratio e
  /// the number of hypotheses is log(1 - p) / log(1 - e) (Civera et al., Algorithm 1).
  double probability = 0.99;
  /// Cap on the number of hypotheses (also the number before any support is found).
  int max_hypotheses = 100;
  /// Rescue of the high-innovation inliers: chi-square test, at this probability, of each
  /// remaining candidate predicted from the state after the low-innovation update (the paper:
  /// 0.99).
  double rescue_probability = 0.99;
};

/// A candidate measurement predicted at the state `s`: fills m (innovation z - h(x), R, and H
/// when `jacobians`); false when it cannot be predicted there (then it supports nothing and is
/// not fused).
using MeasurementPredictor = std::function<bool(const EkfState& s, int candidate, bool jacobians, Measurement* m)>;

struct OnePointRansacReport {
  bool ok = true;            ///< false when an update's S was not positive definite (the state is then as after the last good step)
  int candidates = 0;        ///< measurements given
  int gated = 0;             ///< of those, outside the individual-compatibility gate at the prior (no part in the rest)
  int hypotheses = 0;        ///< hypotheses drawn
  int low_innovation = 0;    ///< the best support, fused in the first update
  int rescued = 0;           ///< high-innovation inliers fused in the second update
  int rejected = 0;          ///< candidates fused by neither
  double nis = 0.0;          ///< NIS of the first update plus that of the second (joint NIS, to first order)
  int nis_dof = 0;
  std::vector<bool> accepted_flags;  ///< per candidate: fused in either update
  std::vector<bool> low_flags;       ///< per candidate: in the best support
};

/// 1-point RANSAC over candidates 0 .. n-1, each predicted by `predict` (at the prior for the
/// hypotheses and the first update, at the updated state for the rescue). Hypotheses are drawn
/// from `rng`, so the result is a function of the state, the measurements and the stream.
/// The state is updated in place. `update` carries the EKF options of both updates; its gate is
/// the individual-compatibility test at the prior that makes a measurement a candidate (the
/// search region of active search); the first update fuses the support ungated, the second
/// gates at rescue_probability.
OnePointRansacReport onePointRansacUpdate(EkfState& state, int n, const MeasurementPredictor& predict,
                                          const OnePointRansacOptions& options, const UpdateOptions& update,
                                          Rng& rng);

/// The number of hypotheses for inlier ratio `inlier_ratio` at probability p, at most `cap`:
/// ceil(log(1 - p) / log(1 - inlier_ratio)), 1 when every candidate is an inlier.
int onePointHypotheses(double inlier_ratio, double p, int cap);

}  // namespace slam
