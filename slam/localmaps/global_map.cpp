#include "slam/localmaps/global_map.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>

#include "slam/util/chi_square.hpp"

namespace slam {

Vec3 localToGlobal(const SE3& T_gb, const Vec3& p_b, Eigen::Matrix<double, 3, 6>* J_pg_Tgb, Mat3* J_pg_pb) {
  return act(T_gb, p_b, J_pg_Tgb, J_pg_pb);
}

SE3 composeBaseFrame(const SE3& T_gb, const SE3& T_bc, Mat6* J_Tgc_Tgb, Mat6* J_Tgc_Tbc) {
  return compose(T_gb, T_bc, J_Tgc_Tgb, J_Tgc_Tbc);
}

SE3 relocateCamera(const SE3& T_gbj, const SE3& T_gbi, const SE3& T_bic, Mat6* J_Tgbj, Mat6* J_Tgbi, Mat6* J_Tbic) {
  // Chain rule over T_bjc = inv(T_gbj) (T_gbi T_bic).
  Mat6 J_A_gbi, J_A_bic, J_I_gbj, J_R_I, J_R_A;
  const SE3 A = compose(T_gbi, T_bic, &J_A_gbi, &J_A_bic);
  const SE3 I = inverse(T_gbj, &J_I_gbj);
  const SE3 R = compose(I, A, &J_R_I, &J_R_A);
  if (J_Tgbj) *J_Tgbj = J_R_I * J_I_gbj;
  if (J_Tgbi) *J_Tgbi = J_R_A * J_A_gbi;
  if (J_Tbic) *J_Tbic = J_R_A * J_A_bic;
  return R;
}

GlobalMap::GlobalMap(int frame, double t) {
  Pose b0;
  b0.frame = frame;
  b0.t = t;
  poses_.push_back(b0);
  P_ = Eigen::MatrixXd::Zero(6, 6);
}

int GlobalMap::findPoint(int id) const {
  for (std::size_t i = 0; i < points_.size(); ++i)
    if (points_[i].id == id) return static_cast<int>(i);
  return -1;
}

int GlobalMap::addBaseFrame(int parent, const SE3& T_rel, const Mat6& P_rel, int frame, double t) {
  const Pose& b = poses_[static_cast<std::size_t>(parent)];
  Mat6 J_b, J_rel;
  Pose nb;
  nb.T = composeBaseFrame(b.T, T_rel, &J_b, &J_rel);
  nb.parent = parent;
  nb.frame = frame;
  nb.t = t;
  const int n = dim();
  nb.offset = n;
  Eigen::MatrixXd P(n + 6, n + 6);
  P.topLeftCorner(n, n) = P_;
  const Eigen::MatrixXd cross = J_b * P_.middleRows(b.offset, 6);  // 6 x n
  P.bottomLeftCorner(6, n) = cross;
  P.topRightCorner(n, 6) = cross.transpose();
  const Mat6 Pnn = J_b * P_.block<6, 6>(b.offset, b.offset) * J_b.transpose() + J_rel * P_rel * J_rel.transpose();
  P.bottomRightCorner(6, 6) = 0.5 * (Pnn + Pnn.transpose());
  P_.swap(P);
  poses_.push_back(nb);
  return static_cast<int>(poses_.size()) - 1;
}

JoinReport GlobalMap::join(int base, const LocalMapSummary& s, int frame, double t, double gate_probability,
                           int* new_base) {
  JoinReport report;
  const int k = static_cast<int>(s.ids.size());
  const int m = 6 + 3 * k;
  const int n = dim();
  const Pose b = poses_[static_cast<std::size_t>(base)];
  const int map_index = base;  // local map i is the one on base frame B_i

  // New values and the Jacobians of the stacked transformation y = f(x_b, x_local):
  // J_G (m x 6) on the base frame's columns, J_L (m x m) block diagonal on the local map.
  Eigen::MatrixXd J_G(m, 6);
  Eigen::MatrixXd J_L = Eigen::MatrixXd::Zero(m, m);
  Mat6 J_b, J_c;
  Pose nb;
  nb.T = composeBaseFrame(b.T, s.T_bc, &J_b, &J_c);
  nb.parent = base;
  nb.frame = frame;
  nb.t = t;
  nb.offset = n;
  J_G.topRows<6>() = J_b;
  J_L.topLeftCorner<6, 6>() = J_c;
  std::vector<Point> added;
  for (int j = 0; j < k; ++j) {
    Eigen::Matrix<double, 3, 6> J_t;
    Mat3 J_p;
    Point q;
    q.id = s.ids[static_cast<std::size_t>(j)];
    q.p = localToGlobal(b.T, s.p_b[static_cast<std::size_t>(j)], &J_t, &J_p);
    q.offset = n + 6 + 3 * j;
    q.map = map_index;
    q.known = s.known[static_cast<std::size_t>(j)];
    J_G.middleRows<3>(6 + 3 * j) = J_t;
    J_L.block<3, 3>(6 + 3 * j, 6 + 3 * j) = J_p;
    added.push_back(q);
  }
  {
    Eigen::MatrixXd P(n + m, n + m);
    P.topLeftCorner(n, n) = P_;
    const Eigen::MatrixXd cross = J_G * P_.middleRows(b.offset, 6);  // m x n
    P.bottomLeftCorner(m, n) = cross;
    P.topRightCorner(n, m) = cross.transpose();
    Eigen::MatrixXd Pnn = J_G * P_.block<6, 6>(b.offset, b.offset) * J_G.transpose() + J_L * s.P * J_L.transpose();
    P.bottomRightCorner(m, m) = 0.5 * (Pnn + Pnn.transpose());
    P_.swap(P);
  }
  poses_.push_back(nb);
  *new_base = static_cast<int>(poses_.size()) - 1;

  // Re-observed features: the constraint p_old - p_new = 0, gated on its own chi-square, then
  // all accepted ones fused in one batch; the new copy is removed afterwards.
  const double gate = chiSquareQuantile(gate_probability, 3);
  std::vector<std::pair<int, int>> fuse;  // (old point index, new point index in `added`)
  std::vector<bool> drop(static_cast<std::size_t>(k), false);
  for (int j = 0; j < k; ++j) {
    const int a = findPoint(added[static_cast<std::size_t>(j)].id);
    if (a < 0) continue;
    drop[static_cast<std::size_t>(j)] = true;
    const Point& pa = points_[static_cast<std::size_t>(a)];
    const Point& pj = added[static_cast<std::size_t>(j)];
    const Vec3 h = pa.p - pj.p;
    const Mat3 S = P_.block<3, 3>(pa.offset, pa.offset) + P_.block<3, 3>(pj.offset, pj.offset) -
                   P_.block<3, 3>(pa.offset, pj.offset) - P_.block<3, 3>(pj.offset, pa.offset);
    const Eigen::LLT<Mat3> llt(0.5 * (S + S.transpose()));
    if (llt.info() != Eigen::Success || !(h.dot(llt.solve(h)) <= gate)) {
      ++report.rejected;
      continue;
    }
    fuse.emplace_back(a, j);
  }
  if (!fuse.empty()) {
    const int f = static_cast<int>(fuse.size());
    const int N = dim();
    Eigen::MatrixXd PHt(N, 3 * f);  // P H^T, H = [.. I (old) .. -I (new) ..]
    Eigen::VectorXd h(3 * f);
    for (int u = 0; u < f; ++u) {
      const Point& pa = points_[static_cast<std::size_t>(fuse[static_cast<std::size_t>(u)].first)];
      const Point& pj = added[static_cast<std::size_t>(fuse[static_cast<std::size_t>(u)].second)];
      PHt.middleCols<3>(3 * u) = P_.middleCols<3>(pa.offset) - P_.middleCols<3>(pj.offset);
      h.segment<3>(3 * u) = pa.p - pj.p;
    }
    Eigen::MatrixXd S(3 * f, 3 * f);
    for (int u = 0; u < f; ++u) {
      const Point& pa = points_[static_cast<std::size_t>(fuse[static_cast<std::size_t>(u)].first)];
      const Point& pj = added[static_cast<std::size_t>(fuse[static_cast<std::size_t>(u)].second)];
      S.middleRows<3>(3 * u) = PHt.middleRows<3>(pa.offset) - PHt.middleRows<3>(pj.offset);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (S + S.transpose()));
    if (llt.info() != Eigen::Success) {
      report.rejected += f;  // jointly degenerate: keep the old estimates, drop the new copies
    } else {
      // B = P H^T L^-T; x -= B L^-1 h (the innovation is 0 - h); P -= B B^T.
      const Eigen::MatrixXd B = llt.matrixL().solve(PHt.transpose()).transpose();
      const Eigen::VectorXd dx = -B * llt.matrixL().solve(h);
      P_.selfadjointView<Eigen::Lower>().rankUpdate(B, -1.0);
      P_.triangularView<Eigen::StrictlyUpper>() = P_.transpose();
      for (Pose& p : poses_) p.T = posePlus(p.T, dx.segment<6>(p.offset));
      for (Point& p : points_) p.p += dx.segment<3>(p.offset);
      for (Point& p : added) p.p += dx.segment<3>(p.offset);
      for (const auto& [a, j] : fuse) ++points_[static_cast<std::size_t>(a)].maps_seen;
      report.fused = f;
    }
  }

  // Keep every row but those of the dropped copies.
  std::vector<int> keep;
  keep.reserve(static_cast<std::size_t>(dim()));
  for (int i = 0; i < n + 6; ++i) keep.push_back(i);
  for (int j = 0; j < k; ++j) {
    if (drop[static_cast<std::size_t>(j)]) continue;
    Point q = added[static_cast<std::size_t>(j)];
    const int old = q.offset;
    q.offset = static_cast<int>(keep.size());
    for (int r = 0; r < 3; ++r) keep.push_back(old + r);
    points_.push_back(q);
    ++report.appended;
  }
  if (static_cast<int>(keep.size()) != dim()) {
    Eigen::MatrixXd P = P_(keep, keep);
    P_.swap(P);
  }
  return report;
}

GlobalBaseFrame GlobalMap::baseFrame(int i) const {
  const Pose& p = poses_[static_cast<std::size_t>(i)];
  GlobalBaseFrame b;
  b.index = i;
  b.parent = p.parent;
  b.frame = p.frame;
  b.t = p.t;
  b.T_gb = p.T;
  b.P = P_.block<6, 6>(p.offset, p.offset);
  return b;
}

Eigen::Matrix<double, 12, 12> GlobalMap::jointCovariance(int i, int j) const {
  const int oi = poses_[static_cast<std::size_t>(i)].offset, oj = poses_[static_cast<std::size_t>(j)].offset;
  Eigen::Matrix<double, 12, 12> C;
  C.topLeftCorner<6, 6>() = P_.block<6, 6>(oi, oi);
  C.topRightCorner<6, 6>() = P_.block<6, 6>(oi, oj);
  C.bottomLeftCorner<6, 6>() = P_.block<6, 6>(oj, oi);
  C.bottomRightCorner<6, 6>() = P_.block<6, 6>(oj, oj);
  return C;
}

std::vector<GlobalBaseFrame> GlobalMap::baseFrames() const {
  std::vector<GlobalBaseFrame> out;
  for (int i = 0; i < baseFrameCount(); ++i) out.push_back(baseFrame(i));
  return out;
}

std::vector<GlobalFeature> GlobalMap::features() const {
  std::vector<GlobalFeature> out;
  for (const Point& p : points_) {
    GlobalFeature f;
    f.id = p.id;
    f.map = p.map;
    f.maps_seen = p.maps_seen;
    f.known = p.known;
    f.p_g = p.p;
    f.P = P_.block<3, 3>(p.offset, p.offset);
    out.push_back(f);
  }
  return out;
}

}  // namespace slam
