// ML intersection of uncertain rays, independent or jointly correlated; derivation in
// docs/projective.md and docs/classification.md (section 3).
#include "slam/geometry/ray_bundle.hpp"

#include <algorithm>
#include <cassert>
#include <functional>

namespace slam {

namespace {

// One linearised ray at X = [p ; 1]: residual, its p-Jacobian and the weight.
struct RayTerm {
  Vec4 d;
  Eigen::Matrix<double, 4, 3> J_d_p;
  Mat4 W;
};

bool rayTerm(const UncertainLine& ray, const Vec3& p, RayTerm* out) {
  Vec4 X;
  X << p, 1.0;
  Mat4 J_d_X;
  Mat46 J_d_L;
  out->d = pointOnLineResidual(X, ray.L, &J_d_X, &J_d_L);
  out->J_d_p = J_d_X.leftCols<3>();
  const Mat4 S = J_d_L * ray.cov * J_d_L.transpose();
  return truncatedPseudoInverse(S, 2, &out->W);
}

// Linear start from unit-norm rays: minimise sum_i |(I - u_i u_i^T)(p - c_i)|^2, c_i =
// Lh x L0 / |Lh|^2 the point of ray i closest to the origin. Only numerically parallel rays
// fail here; a weak but finite intersection is judged by the condition of the weighted
// normal matrix in gaussNewton.
bool linearStart(const std::vector<Vec6>& L, Vec3* p, std::string* reason) {
  Mat3 A = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (std::size_t i = 0; i < L.size(); ++i) {
    const Vec3 Lh = L[i].head<3>();
    const Vec3 L0 = L[i].tail<3>();
    if (!(Lh.norm() > 1e-9)) {
      *reason = "no finite intersection (ray " + std::to_string(i) + " lies at infinity)";
      return false;
    }
    const Vec3 u = Lh.normalized();
    const Mat3 Pu = Mat3::Identity() - u * u.transpose();
    A += Pu;
    b += Pu * (Lh.cross(L0) / Lh.squaredNorm());
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es0(A);
  if (!(es0.eigenvalues()(0) > 1e-14 * es0.eigenvalues()(2))) {
    *reason = "no finite intersection (rays parallel)";
    return false;
  }
  *p = A.ldlt().solve(b);
  return true;
}

// linearise(p, &N, &g, &T): the normal matrix, gradient and statistic at p, false (with
// res->reason set) if the weights cannot be formed.
using Linearise = std::function<bool(const Vec3&, Mat3*, Vec3*, double*)>;

// Gauss-Newton with the weights held at the current iterate (they depend on p through
// J_d_L = -Π(X)^T D), re-evaluated each iteration; then the figures at the final point.
void gaussNewton(Vec3 p, const RayBundleOptions& o, const Linearise& linearise, RayBundleResult* res) {
  Mat3 N;
  Vec3 g;
  double T = NAN;
  bool converged = false;
  for (int it = 0; it < o.max_iterations; ++it) {
    if (!linearise(p, &N, &g, &T)) return;
    const Eigen::LDLT<Mat3> ldlt(N);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
      res->reason = "singular normal matrix";
      return;
    }
    const Vec3 step = -ldlt.solve(g);
    const Mat3 cov = ldlt.solve(Mat3::Identity());
    p += step;
    res->iterations = it + 1;
    if (!step.allFinite()) {
      res->reason = "non-finite Gauss-Newton step";
      return;
    }
    if (step.norm() <= o.tolerance * (p.norm() + std::sqrt(std::max(cov.trace(), 0.0)))) {
      converged = true;
      break;
    }
  }
  if (!linearise(p, &N, &g, &T)) return;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(N);
  const Vec3 lambda = es.eigenvalues();
  res->p_w = p;
  res->T = T;
  res->condition = lambda(0) > 0.0 ? lambda(2) / lambda(0) : INFINITY;
  if (lambda(0) > 0.0) {
    const Mat3 V = es.eigenvectors();
    res->cov = V * lambda.cwiseInverse().asDiagonal() * V.transpose();
  }
  if (!(res->condition <= o.max_condition)) {
    res->reason = "poor conditioning (condition number " + std::to_string(res->condition) + ")";
    return;
  }
  if (!converged) {
    res->reason = "no convergence in " + std::to_string(o.max_iterations) + " iterations";
    return;
  }
  res->ok = true;
}

}  // namespace

RayBundleResult intersectRays(const std::vector<UncertainLine>& rays_in, const RayBundleOptions& o) {
  RayBundleResult res;
  const int n = static_cast<int>(rays_in.size());
  res.dof = 2 * n - 3;
  if (n < 2) {
    res.reason = "too few rays (need at least 2)";
    return res;
  }
  // Unit-norm rays with covariances on the Plücker tangent space: T does not depend on the
  // rays' scales, and the 1e-12 rank floor of the weights is relative to a unit entity.
  std::vector<UncertainLine> rays;
  std::vector<Vec6> L;
  rays.reserve(rays_in.size());
  for (const UncertainLine& r : rays_in) rays.push_back(normalized(r)), L.push_back(rays.back().L);
  Vec3 p;
  if (!linearStart(L, &p, &res.reason)) return res;

  std::vector<RayTerm> terms(rays.size());
  auto linearise = [&](const Vec3& at, Mat3* N, Vec3* g, double* T) -> bool {
    N->setZero();
    g->setZero();
    *T = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!rayTerm(rays[i], at, &terms[i])) {
        res.reason = "singular covariance of ray " + std::to_string(i);
        return false;
      }
      const RayTerm& t = terms[i];
      const Eigen::Matrix<double, 3, 4> JtW = t.J_d_p.transpose() * t.W;
      *N += JtW * t.J_d_p;
      *g += JtW * t.d;
      *T += t.d.dot(t.W * t.d);
    }
    *N = 0.5 * (*N + N->transpose());
    return true;
  };
  gaussNewton(p, o, linearise, &res);
  return res;
}

RayBundleResult intersectCorrelatedRays(const std::vector<Vec6>& lines_in, const Eigen::MatrixXd& cov_in,
                                        const RayBundleOptions& o) {
  RayBundleResult res;
  const int n = static_cast<int>(lines_in.size());
  res.dof = 2 * n - 3;
  if (n < 2) {
    res.reason = "too few rays (need at least 2)";
    return res;
  }
  assert(cov_in.rows() == 6 * n && cov_in.cols() == 6 * n);
  // Unit-norm rays, the joint covariance mapped by each ray's normalisation Jacobian (radial
  // part and Plücker-constraint normal removed, as normalized(UncertainLine) does).
  std::vector<Vec6> L(lines_in.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  const Mat6 D = plueckerDuality();
  for (int i = 0; i < n; ++i) {
    Mat6 J;
    L[i] = sphericalNormalize<6>(lines_in[i], &J);
    const Vec6 nn = D * L[i];
    M.block<6, 6>(6 * i, 6 * i) = (Mat6::Identity() - nn * nn.transpose() / nn.squaredNorm()) * J;
  }
  const Eigen::MatrixXd cov = M * cov_in * M.transpose();
  Vec3 p;
  if (!linearStart(L, &p, &res.reason)) return res;

  Eigen::VectorXd d(4 * n);
  Eigen::MatrixXd J_d_p(4 * n, 3), J_d_L = Eigen::MatrixXd::Zero(4 * n, 6 * n);
  auto linearise = [&](const Vec3& at, Mat3* N, Vec3* g, double* T) -> bool {
    Vec4 X;
    X << at, 1.0;
    for (int i = 0; i < n; ++i) {
      Mat4 J_X;
      Mat46 J_L;
      d.segment<4>(4 * i) = pointOnLineResidual(X, L[i], &J_X, &J_L);
      J_d_p.block<4, 3>(4 * i, 0) = J_X.leftCols<3>();
      J_d_L.block<4, 6>(4 * i, 6 * i) = J_L;
    }
    Eigen::MatrixXd S = J_d_L * cov * J_d_L.transpose();
    S = 0.5 * (S + S.transpose()).eval();
    // Rank 2n: each residual stays in the pencil of planes through its ray (docs/projective.md).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
    const Eigen::VectorXd lam = es.eigenvalues();  // ascending
    const int r = 2 * n, m = 4 * n;
    if (!(lam(m - r) > 1e-12 * lam(m - 1)) || !lam.allFinite()) {
      res.reason = "singular joint covariance of the rays";
      return false;
    }
    const Eigen::MatrixXd V = es.eigenvectors().rightCols(r);
    const Eigen::MatrixXd W = V * lam.tail(r).cwiseInverse().asDiagonal() * V.transpose();
    const Eigen::MatrixXd JtW = J_d_p.transpose() * W;
    *N = JtW * J_d_p;
    *N = 0.5 * (*N + N->transpose());
    *g = JtW * d;
    *T = d.dot(W * d);
    return true;
  };
  gaussNewton(p, o, linearise, &res);
  return res;
}

}  // namespace slam
