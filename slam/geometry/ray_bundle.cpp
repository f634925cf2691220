// ML intersection of uncertain rays; derivation in docs/projective.md.
#include "slam/geometry/ray_bundle.hpp"

#include <algorithm>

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
  rays.reserve(rays_in.size());
  for (const UncertainLine& r : rays_in) rays.push_back(normalized(r));

  // Linear start: minimise sum_i |(I - u_i u_i^T)(p - c_i)|^2, c_i = Lh x L0 / |Lh|^2 the
  // point of ray i closest to the origin.
  Mat3 A = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 Lh = rays[i].L.head<3>();
    const Vec3 L0 = rays[i].L.tail<3>();
    if (!(Lh.norm() > 1e-9)) {
      res.reason = "no finite intersection (ray " + std::to_string(i) + " lies at infinity)";
      return res;
    }
    const Vec3 u = Lh.normalized();
    const Vec3 c = Lh.cross(L0) / Lh.squaredNorm();
    const Mat3 Pu = Mat3::Identity() - u * u.transpose();
    A += Pu;
    b += Pu * c;
  }
  // Only numerically parallel rays fail here; a weak but finite intersection is judged by
  // the condition of the weighted normal matrix below.
  const Eigen::SelfAdjointEigenSolver<Mat3> es0(A);
  if (!(es0.eigenvalues()(0) > 1e-14 * es0.eigenvalues()(2))) {
    res.reason = "no finite intersection (rays parallel)";
    return res;
  }
  Vec3 p = A.ldlt().solve(b);

  // Gauss-Newton with the weights held at the current iterate (they depend on p through
  // J_d_L = -Π(X)^T D), re-evaluated each iteration.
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

  Mat3 N;
  Vec3 g;
  double T = NAN;
  bool converged = false;
  for (int it = 0; it < o.max_iterations; ++it) {
    if (!linearise(p, &N, &g, &T)) return res;
    const Eigen::LDLT<Mat3> ldlt(N);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) {
      res.reason = "singular normal matrix";
      return res;
    }
    const Vec3 step = -ldlt.solve(g);
    const Mat3 cov = ldlt.solve(Mat3::Identity());
    p += step;
    res.iterations = it + 1;
    if (!step.allFinite()) {
      res.reason = "non-finite Gauss-Newton step";
      return res;
    }
    if (step.norm() <= o.tolerance * (p.norm() + std::sqrt(std::max(cov.trace(), 0.0)))) {
      converged = true;
      break;
    }
  }
  // Figures at the final point.
  if (!linearise(p, &N, &g, &T)) return res;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(N);
  const Vec3 lambda = es.eigenvalues();
  res.p_w = p;
  res.T = T;
  res.condition = lambda(0) > 0.0 ? lambda(2) / lambda(0) : INFINITY;
  if (lambda(0) > 0.0) {
    const Mat3 V = es.eigenvectors();
    res.cov = V * lambda.cwiseInverse().asDiagonal() * V.transpose();
  }
  if (!(res.condition <= o.max_condition)) {
    res.reason = "poor conditioning (condition number " + std::to_string(res.condition) + ")";
    return res;
  }
  if (!converged) {
    res.reason = "no convergence in " + std::to_string(o.max_iterations) + " iterations";
    return res;
  }
  res.ok = true;
  return res;
}

}  // namespace slam
