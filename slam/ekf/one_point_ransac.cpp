#include "slam/ekf/one_point_ransac.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cassert>
#include <cmath>

#include "slam/util/chi_square.hpp"

namespace slam {

int onePointHypotheses(double inlier_ratio, double p, int cap) {
  if (!(inlier_ratio > 0.0)) return cap;
  if (inlier_ratio >= 1.0) return std::min(1, cap);
  const double h = std::ceil(std::log1p(-p) / std::log1p(-inlier_ratio));
  return static_cast<int>(std::min<double>(std::max(h, 1.0), cap));
}

namespace {

// One measurement against the state: its P H^T and the Cholesky factor of S = H P H^T + R;
// false when S is not positive definite.
bool factorSingle(const EkfState& s, const Measurement& m, Eigen::MatrixXd* PHt, Eigen::LLT<Eigen::MatrixXd>* llt) {
  const int r = static_cast<int>(m.innovation.size());
  const auto P = s.P();
  PHt->setZero(s.dim(), r);
  for (const BlockJacobian& bj : m.H) {
    const StateBlock& b = s.block(bj.block);
    PHt->noalias() += P.middleCols(b.offset + bj.col_offset, bj.J.cols()) * bj.J.transpose();
  }
  Eigen::MatrixXd S = m.R;
  for (const BlockJacobian& bj : m.H) {
    const StateBlock& b = s.block(bj.block);
    S.noalias() += bj.J * PHt->middleRows(b.offset + bj.col_offset, bj.J.cols());
  }
  llt->compute(0.5 * (S + S.transpose()));
  return llt->info() == Eigen::Success;
}

}  // namespace

OnePointRansacReport onePointRansacUpdate(EkfState& state, int n, const MeasurementPredictor& predict,
                                          const OnePointRansacOptions& options, const UpdateOptions& update,
                                          Rng& rng) {
  assert(options.inlier_threshold > 0.0 && options.probability > 0.0 && options.probability < 1.0);
  assert(options.max_hypotheses >= 1);
  OnePointRansacReport rep;
  rep.candidates = n;
  rep.accepted_flags.assign(static_cast<std::size_t>(n), false);
  rep.low_flags.assign(static_cast<std::size_t>(n), false);
  rep.rejected = n;
  if (n == 0) return rep;

  // Every candidate at the prior, with its Jacobians (the hypotheses and the first update use them).
  // Candidates outside the individual-compatibility gate of `update` (the search region of
  // active search) take no part.
  std::vector<Measurement> prior(static_cast<std::size_t>(n));
  std::vector<Eigen::VectorXd> dx_single(static_cast<std::size_t>(n));
  std::vector<int> usable;
  Eigen::MatrixXd PHt;
  Eigen::LLT<Eigen::MatrixXd> llt;
  for (int k = 0; k < n; ++k) {
    Measurement& m = prior[static_cast<std::size_t>(k)];
    if (!predict(state, k, true, &m) || !factorSingle(state, m, &PHt, &llt)) continue;
    const int r = static_cast<int>(m.innovation.size());
    const Eigen::VectorXd w = llt.solve(m.innovation);
    const bool gate_on = r < static_cast<int>(update.gate_by_dof.size()) && update.gate_by_dof[static_cast<std::size_t>(r)] > 0.0;
    if (gate_on && !(m.innovation.dot(w) <= update.gate_by_dof[static_cast<std::size_t>(r)])) continue;
    // The hypothesis of candidate k: the mean corrected by k alone, dx = P H^T S^-1 nu.
    dx_single[static_cast<std::size_t>(k)] = PHt * w;
    if (dx_single[static_cast<std::size_t>(k)].allFinite()) usable.push_back(k);
  }
  rep.gated = n - static_cast<int>(usable.size());
  if (usable.empty()) return rep;

  // Hypotheses: the state corrected by one random candidate; support: the candidates its
  // prediction explains within the threshold. The number of hypotheses shrinks with the best
  // support's inlier ratio (Civera et al., Algorithm 1, with m = 1 point per hypothesis).
  const Eigen::VectorXd x0 = state.x();
  const double thr2 = options.inlier_threshold * options.inlier_threshold;
  std::vector<bool> support(static_cast<std::size_t>(n)), best(static_cast<std::size_t>(n), false);
  int best_count = 0, budget = options.max_hypotheses;
  Measurement mk;
  for (int h = 0; h < budget; ++h) {
    ++rep.hypotheses;
    const int j = usable[static_cast<std::size_t>(rng.uniformInt(usable.size()))];
    state.correct(dx_single[static_cast<std::size_t>(j)], false);  // the mean only: x (+) dx block by block
    int count = 0;
    std::fill(support.begin(), support.end(), false);
    for (int k : usable) {
      if (!predict(state, k, false, &mk) || !(mk.innovation.squaredNorm() <= thr2)) continue;
      support[static_cast<std::size_t>(k)] = true;
      ++count;
    }
    state.x() = x0;
    if (count > best_count) {
      best_count = count;
      best = support;
      budget = std::max(h + 1, onePointHypotheses(static_cast<double>(count) / static_cast<double>(usable.size()),
                                                  options.probability, options.max_hypotheses));
    }
  }

  // Low-innovation inliers: one EKF update, ungated (they were chosen as consistent).
  UpdateOptions first = update;
  first.gate_by_dof.clear();
  std::vector<Measurement> low;
  std::vector<int> low_index;
  for (int k : usable)
    if (best[static_cast<std::size_t>(k)]) low.push_back(prior[static_cast<std::size_t>(k)]), low_index.push_back(k);
  if (!low.empty()) {
    const UpdateReport r1 = ekfUpdate(state, low, first);
    if (!r1.ok) {
      rep.ok = false;
      return rep;
    }
    rep.nis += r1.nis;
    rep.nis_dof += r1.nis_dof;
    for (std::size_t i = 0; i < low_index.size(); ++i) {
      rep.low_flags[static_cast<std::size_t>(low_index[i])] = true;
      rep.accepted_flags[static_cast<std::size_t>(low_index[i])] = true;
    }
    rep.low_innovation = static_cast<int>(low.size());
  }

  // Rescue: the others predicted again from the updated state, each tested on its own
  // chi-square there (S = H P+ H^T + R), those that pass fused in a second update.
  std::vector<Measurement> high;
  std::vector<int> high_index;
  int max_rows = 0;
  for (int k : usable) {
    if (best[static_cast<std::size_t>(k)]) continue;
    Measurement m;
    if (!predict(state, k, true, &m)) continue;
    max_rows = std::max(max_rows, static_cast<int>(m.innovation.size()));
    high.push_back(std::move(m));
    high_index.push_back(k);
  }
  if (!high.empty()) {
    UpdateOptions second = update;
    second.gate_by_dof.assign(static_cast<std::size_t>(max_rows) + 1, 0.0);
    for (int r = 1; r <= max_rows; ++r)
      second.gate_by_dof[static_cast<std::size_t>(r)] = chiSquareQuantile(options.rescue_probability, r);
    const UpdateReport r2 = ekfUpdate(state, high, second);
    if (!r2.ok) {
      rep.ok = false;
      rep.rejected = n - rep.low_innovation;
      return rep;
    }
    rep.nis += r2.nis;
    rep.nis_dof += r2.nis_dof;
    for (std::size_t i = 0; i < high_index.size(); ++i)
      if (r2.accepted_flags[i]) rep.accepted_flags[static_cast<std::size_t>(high_index[i])] = true;
    rep.rescued = r2.accepted;
  }
  rep.rejected = n - rep.low_innovation - rep.rescued;
  return rep;
}

}  // namespace slam
