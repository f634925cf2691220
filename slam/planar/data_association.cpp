#include "slam/planar/data_association.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "slam/planar/range_bearing.hpp"
#include "slam/util/chi_square.hpp"

namespace slam {

const char* associationMethodName(AssociationMethod m) {
  switch (m) {
    case AssociationMethod::Known: return "known";
    case AssociationMethod::NearestNeighbour: return "nn";
    case AssociationMethod::Jcbb: return "jcbb";
  }
  return "?";
}

namespace {

void check(const std::vector<Vec2>& z, const Mat2& R, const std::vector<Vec2>& z_hat, const Eigen::MatrixXd& C) {
  const Eigen::Index n = 2 * static_cast<Eigen::Index>(z_hat.size());
  if (C.rows() != n || C.cols() != n)
    throw std::invalid_argument("associate: C is " + std::to_string(C.rows()) + " x " + std::to_string(C.cols()) +
                                ", expected 2L x 2L = " + std::to_string(n) + " x " + std::to_string(n));
  if (!R.allFinite() || !(R(0, 0) > 0.0) || !(R(1, 1) > 0.0))
    throw std::invalid_argument("associate: R must be finite with a positive diagonal");
  for (const Vec2& v : z)
    if (!v.allFinite()) throw std::invalid_argument("associate: a return is not finite");
}

// The innovation of return k against landmark i, bearing wrapped.
Vec2 innovation(const std::vector<Vec2>& z, const std::vector<Vec2>& z_hat, int k, int i) {
  return rangeBearingInnovation(z[static_cast<std::size_t>(k)], z_hat[static_cast<std::size_t>(i)]);
}

struct Candidate {
  int landmark;
  double d2;
};

// Per return, the individually compatible landmarks, nearest first (ties: lower index).
std::vector<std::vector<Candidate>> individuallyCompatible(const std::vector<Vec2>& z, const Mat2& R,
                                                           const std::vector<Vec2>& z_hat, const Eigen::MatrixXd& C,
                                                           double gate) {
  std::vector<std::vector<Candidate>> out(z.size());
  for (int i = 0; i < static_cast<int>(z_hat.size()); ++i) {
    const Mat2 S = C.block<2, 2>(2 * i, 2 * i) + R;
    const Eigen::LLT<Mat2> llt(S);
    if (llt.info() != Eigen::Success) continue;
    for (int k = 0; k < static_cast<int>(z.size()); ++k) {
      const Vec2 nu = innovation(z, z_hat, k, i);
      const double d2 = nu.dot(llt.solve(nu));
      if (d2 <= gate) out[static_cast<std::size_t>(k)].push_back({i, d2});
    }
  }
  for (auto& c : out)
    std::sort(c.begin(), c.end(), [](const Candidate& a, const Candidate& b) {
      return std::tie(a.d2, a.landmark) < std::tie(b.d2, b.landmark);
    });
  return out;
}

class JcbbSearch {
 public:
  JcbbSearch(const std::vector<Vec2>& z, const Mat2& R, const std::vector<Vec2>& z_hat, const Eigen::MatrixXd& C,
             const std::vector<std::vector<Candidate>>& ic, const AssociationOptions& o)
      : z_(z), R_(R), z_hat_(z_hat), C_(C), ic_(ic), o_(o), current_(z.size(), -1), best_(z.size(), -1),
        used_(z_hat.size(), false) {
    // The joint gate of p pairings, p = 0..m (chi-square, 2p dof).
    joint_gate_.assign(z.size() + 1, 0.0);
    for (std::size_t p = 1; p <= z.size(); ++p)
      joint_gate_[p] = chiSquareQuantile(o.joint_probability, 2 * static_cast<int>(p));
  }

  void run() { visit(0, 0); }
  const std::vector<int>& best() const { return best_; }
  int bestPairs() const { return best_pairs_; }
  double bestD2() const { return best_d2_; }
  long nodes() const { return nodes_; }
  bool limited() const { return limited_; }

 private:
  double jointD2() const { return jointMahalanobis(z_, R_, z_hat_, C_, current_); }

  void visit(int k, int pairs) {
    if (limited_) return;
    if (++nodes_ > o_.max_nodes) {
      limited_ = true;
      return;
    }
    const int m = static_cast<int>(z_.size());
    if (k == m) {
      const double d2 = pairs > 0 ? jointD2() : 0.0;
      if (pairs > best_pairs_ || (pairs == best_pairs_ && d2 < best_d2_)) {
        best_ = current_;
        best_pairs_ = pairs;
        best_d2_ = d2;
      }
      return;
    }
    for (const Candidate& c : ic_[static_cast<std::size_t>(k)]) {
      if (used_[static_cast<std::size_t>(c.landmark)]) continue;
      current_[static_cast<std::size_t>(k)] = c.landmark;
      const double d2 = jointD2();
      if (d2 <= joint_gate_[static_cast<std::size_t>(pairs + 1)]) {
        used_[static_cast<std::size_t>(c.landmark)] = true;
        visit(k + 1, pairs + 1);
        used_[static_cast<std::size_t>(c.landmark)] = false;
      }
      current_[static_cast<std::size_t>(k)] = -1;
      if (limited_) return;
    }
    // Return k unpaired: worth it only if the returns after it could still beat the best.
    if (pairs + (m - k - 1) > best_pairs_) visit(k + 1, pairs);
  }

  const std::vector<Vec2>& z_;
  const Mat2& R_;
  const std::vector<Vec2>& z_hat_;
  const Eigen::MatrixXd& C_;
  const std::vector<std::vector<Candidate>>& ic_;
  const AssociationOptions& o_;
  std::vector<int> current_, best_;
  std::vector<bool> used_;
  std::vector<double> joint_gate_;
  int best_pairs_ = 0;
  double best_d2_ = 0.0;
  long nodes_ = 0;
  bool limited_ = false;
};

}  // namespace

double jointMahalanobis(const std::vector<Vec2>& z, const Mat2& R, const std::vector<Vec2>& z_hat,
                        const Eigen::MatrixXd& C, const std::vector<int>& pairing) {
  std::vector<int> ks;
  for (int k = 0; k < static_cast<int>(pairing.size()); ++k)
    if (pairing[static_cast<std::size_t>(k)] >= 0) ks.push_back(k);
  if (ks.empty()) return 0.0;
  const int p = static_cast<int>(ks.size());
  Eigen::VectorXd nu(2 * p);
  Eigen::MatrixXd S(2 * p, 2 * p);
  for (int a = 0; a < p; ++a) {
    const int ia = pairing[static_cast<std::size_t>(ks[static_cast<std::size_t>(a)])];
    nu.segment<2>(2 * a) = innovation(z, z_hat, ks[static_cast<std::size_t>(a)], ia);
    for (int b = 0; b < p; ++b) {
      const int ib = pairing[static_cast<std::size_t>(ks[static_cast<std::size_t>(b)])];
      S.block<2, 2>(2 * a, 2 * b) = C.block<2, 2>(2 * ia, 2 * ib);
    }
    S.block<2, 2>(2 * a, 2 * a) += R;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  if (llt.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return nu.dot(llt.solve(nu));
}

AssociationResult associate(const std::vector<Vec2>& z, const Mat2& R, const std::vector<Vec2>& z_hat,
                            const Eigen::MatrixXd& C, const AssociationOptions& o) {
  if (o.method == AssociationMethod::Known)
    throw std::invalid_argument("associate: method 'known' uses the returns' ids, there is nothing to associate");
  if (!(o.gate_probability > 0.0 && o.gate_probability < 1.0))
    throw std::invalid_argument("associate: gate_probability must be in (0, 1)");
  if (!(o.joint_probability > 0.0 && o.joint_probability < 1.0))
    throw std::invalid_argument("associate: joint_probability must be in (0, 1)");
  if (o.max_nodes < 1) throw std::invalid_argument("associate: max_nodes must be >= 1");
  if (o.confirm_hits < 1 || o.confirm_scans < 1)
    throw std::invalid_argument("associate: confirm_hits and confirm_scans must be >= 1");
  check(z, R, z_hat, C);
  const auto ic = individuallyCompatible(z, R, z_hat, C, chiSquareQuantile(o.gate_probability, 2));

  AssociationResult r;
  std::vector<int> pairing(z.size(), -1);
  if (o.method == AssociationMethod::NearestNeighbour) {
    std::vector<std::tuple<double, int, int>> all;  // (d2, return, landmark)
    for (int k = 0; k < static_cast<int>(z.size()); ++k)
      for (const Candidate& c : ic[static_cast<std::size_t>(k)]) all.emplace_back(c.d2, k, c.landmark);
    std::sort(all.begin(), all.end());
    std::vector<bool> used(z_hat.size(), false);
    for (const auto& [d2, k, i] : all) {
      if (pairing[static_cast<std::size_t>(k)] >= 0 || used[static_cast<std::size_t>(i)]) continue;
      pairing[static_cast<std::size_t>(k)] = i;
      used[static_cast<std::size_t>(i)] = true;
    }
  } else {
    JcbbSearch search(z, R, z_hat, C, ic, o);
    search.run();
    pairing = search.best();
    r.nodes = search.nodes();
    r.node_limit = search.limited();
  }
  r.landmark.resize(z.size());
  for (std::size_t k = 0; k < z.size(); ++k) {
    if (pairing[k] >= 0) {
      r.landmark[k] = pairing[k];
      ++r.pairs;
    } else {
      r.landmark[k] = ic[k].empty() ? AssociationResult::kNew : AssociationResult::kDropped;
    }
  }
  r.joint_d2 = jointMahalanobis(z, R, z_hat, C, pairing);
  return r;
}

}  // namespace slam
