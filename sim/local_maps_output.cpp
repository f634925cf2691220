#include "sim/local_maps_output.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "slam/util/chi_square.hpp"

namespace sim {

namespace {

template <int N>
double nees(const Eigen::Matrix<double, N, 1>& e, const Eigen::Matrix<double, N, N>& P) {
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(P);
  if (llt.info() != Eigen::Success) return NAN;
  return e.dot(llt.solve(e));
}

// Fraction of the finite values inside [chi2(0.025), chi2(0.975)] of `dof`, and their mean.
void inBand(const std::vector<double>& v, const std::vector<bool>& use, int dof, double* fraction, double* mean,
            int* count) {
  const double lo = slam::chiSquareQuantile(0.025, dof), hi = slam::chiSquareQuantile(0.975, dof);
  int n = 0, in = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!use[i] || !std::isfinite(v[i])) continue;
    ++n;
    sum += v[i];
    if (v[i] >= lo && v[i] <= hi) ++in;
  }
  *count = n;
  *fraction = n ? static_cast<double>(in) / n : NAN;
  *mean = n ? sum / n : NAN;
}

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

LocalMapsResult scoreLocalMaps(const slam::LocalMapsEstimator& est, const TruthSource& truth,
                               const std::vector<FrameMetrics>& frames, const std::vector<slam::SE3>& frame_truth) {
  LocalMapsResult lm;
  lm.method = est.options().method == slam::LocalMapsOptions::Method::Joined ? "joined" : "base_frames";
  lm.max_features = est.options().max_features;
  const slam::GlobalMapEstimate g = est.globalMapEstimate();
  lm.base_frames = g.base_frames;
  for (const slam::GlobalBaseFrame& b : lm.base_frames) {
    slam::SE3 T;
    bool found = false;
    for (std::size_t i = 0; i < frames.size() && i < frame_truth.size(); ++i)
      if (frames[i].frame == b.frame) T = frame_truth[i], found = true;
    // B_0 is the world frame itself: exact, nothing to score.
    if (b.index == 0) T = slam::SE3::Identity();
    lm.base_frame_truth.push_back(T);
    lm.base_frame_nees.push_back(b.index == 0 || !found ? NAN : nees<6>(slam::poseMinus(T, b.T_gb), b.P));
  }
  lm.features = g.features;
  for (const slam::GlobalFeature& f : lm.features) {
    slam::Vec6 y;
    int object = -1;
    if (!truth.feature(f.id, &y, &object)) y.setConstant(NAN);
    lm.feature_truth.push_back(y.head<3>());
    lm.feature_nees.push_back(y.allFinite() ? nees<3>(Eigen::Vector3d(y.head<3>() - f.p_g), f.P) : NAN);
  }
  lm.maps = est.localMaps();
  lm.global_seconds = est.globalSeconds();
  return lm;
}

void writeLocalMapsFiles(const LocalMapsResult& lm, StagedDirectory& out) {
  {
    TextFile f(out.file("global_base_frames.csv"));
    f.printf(
        "index,parent,frame,t,tx,ty,tz,qx,qy,qz,qw,c11,c12,c13,c14,c15,c16,c22,c23,c24,c25,c26,c33,c34,c35,c36,c44,"
        "c45,c46,c55,c56,c66,true_tx,true_ty,true_tz,true_qx,true_qy,true_qz,true_qw,nees\n");
    for (std::size_t k = 0; k < lm.base_frames.size(); ++k) {
      const slam::GlobalBaseFrame& b = lm.base_frames[k];
      const Eigen::Quaterniond q(b.T_gb.R);
      const Eigen::Quaterniond qt(lm.base_frame_truth[k].R);
      f.printf("%d,%d,%d,%.9f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", b.index, b.parent, b.frame, b.t, b.T_gb.t.x(),
               b.T_gb.t.y(), b.T_gb.t.z(), q.x(), q.y(), q.z(), q.w());
      for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) f.printf(",%.17g", b.P(i, j));
      const slam::SE3& T = lm.base_frame_truth[k];
      f.printf(",%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", T.t.x(), T.t.y(), T.t.z(), qt.x(), qt.y(), qt.z(),
               qt.w(), lm.base_frame_nees[k]);
    }
    f.close();
  }
  {
    TextFile f(out.file("global_features.csv"));
    f.printf("id,map,maps_seen,known,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,true_x,true_y,true_z,nees\n");
    for (std::size_t k = 0; k < lm.features.size(); ++k) {
      const slam::GlobalFeature& g = lm.features[k];
      const Eigen::Vector3d& t = lm.feature_truth[k];
      f.printf("%d,%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", g.id,
               g.map, g.maps_seen, g.known ? 1 : 0, g.p_g.x(), g.p_g.y(), g.p_g.z(), g.P(0, 0), g.P(0, 1), g.P(0, 2),
               g.P(1, 1), g.P(1, 2), g.P(2, 2), t.x(), t.y(), t.z(), lm.feature_nees[k]);
    }
    f.close();
  }
  {
    TextFile f(out.file("local_maps.csv"));
    f.printf("map,base,opened_frame,closed_frame,reopened,id,known,x_b,y_b,z_b,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz\n");
    for (const slam::LocalMapRecord& m : lm.maps) {
      const slam::LocalMapSummary& s = m.summary;
      for (std::size_t i = 0; i < s.ids.size(); ++i) {
        const int o = 6 + 3 * static_cast<int>(i);
        const Eigen::Matrix3d P = s.P.block<3, 3>(o, o);
        f.printf("%d,%d,%d,%d,%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", m.index, m.base,
                 m.opened_frame, m.closed_frame, m.reopened, s.ids[i], s.known[i] ? 1 : 0, s.p_b[i].x(), s.p_b[i].y(),
                 s.p_b[i].z(), P(0, 0), P(0, 1), P(0, 2), P(1, 1), P(1, 2), P(2, 2));
      }
    }
    f.close();
  }
}

nlohmann::json localMapsSummary(const LocalMapsResult& lm) {
  nlohmann::json j;
  j["method"] = lm.method;
  j["max_features"] = lm.max_features;
  j["local_maps"] = lm.maps.size();
  j["base_frames"] = lm.base_frames.size();
  j["features"] = lm.features.size();
  double frac = 0.0, mean = 0.0;
  int n = 0;
  inBand(lm.base_frame_nees, std::vector<bool>(lm.base_frame_nees.size(), true), 6, &frac, &mean, &n);
  j["base_frame_nees"] = {{"scored", n}, {"mean", number(mean)}, {"fraction_in_95", number(frac)}, {"dof", 6}};
  std::vector<bool> use;
  for (const slam::GlobalFeature& f : lm.features) use.push_back(!f.known);
  inBand(lm.feature_nees, use, 3, &frac, &mean, &n);
  j["feature_nees"] = {{"scored", n}, {"mean", number(mean)}, {"fraction_in_95", number(frac)}, {"dof", 3}};
  return j;
}

}  // namespace sim
