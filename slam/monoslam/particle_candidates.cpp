// Partially initialised features: ray blocks, particle reweighting, conversion and giving up.
// docs/landmarks.md, section 7.
#include "slam/monoslam/particle_candidates.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace slam {

Eigen::Matrix2d blockInnovationCovariance(const EkfState& state, BlockId camera, BlockId feature,
                                          const LandmarkPrediction& pr, double sigma) {
  const auto P = state.P();
  const int c = state.block(camera).offset;  // (r, q): the first 7 components of the camera
  const StateBlock& b = state.block(feature);
  const Eigen::Matrix2d cross = pr.J_uv_cam * P.block(c, b.offset, 7, b.size) * pr.J_uv_x.transpose();
  Eigen::Matrix2d S = pr.J_uv_cam * P.block<7, 7>(c, c) * pr.J_uv_cam.transpose() + cross + cross.transpose() +
                      pr.J_uv_x * P.block(b.offset, b.offset, b.size, b.size) * pr.J_uv_x.transpose() +
                      Eigen::Matrix2d::Identity() * sigma * sigma;
  return 0.5 * (S + S.transpose());
}

void ParticleCandidates::add(EkfState& state, BlockId camera, const Pinhole& cam, const CameraPoseQ& T, int id,
                             const Eigen::Vector2d& uv, double sigma_px, int frame) {
  Eigen::Matrix<double, 6, 7> J_cam;
  Eigen::Matrix<double, 6, 2> J_uv;
  const Ray6 ray = viewingRay(cam, T, uv, &J_cam, &J_uv);
  Candidate c(o_);
  c.first_frame = frame;
  c.block = state.addBlockFrom(kParticleRayKind, ray, {{camera, 0, J_cam}},
                               sigma_px * sigma_px * J_uv * J_uv.transpose());
  candidates_.erase(id);
  candidates_.emplace(id, std::move(c));
}

bool ParticleCandidates::remove(EkfState& state, int id) {
  const auto it = candidates_.find(id);
  if (it == candidates_.end()) return false;
  state.removeBlock(it->second.block);
  candidates_.erase(it);
  return true;
}

const ParticleCandidates::Candidate* ParticleCandidates::find(int id) const {
  const auto it = candidates_.find(id);
  return it == candidates_.end() ? nullptr : &it->second;
}

ParticleCandidates::Outcome ParticleCandidates::update(EkfState& state, BlockId camera, const Pinhole& cam,
                                                       const CameraPoseQ& T,
                                                       const std::map<int, const FeatureMeasurement*>& by_id,
                                                       double gate_chi2, double margin_px, int xyz_kind) {
  Outcome out;
  std::vector<double> loglik;
  for (auto it = candidates_.begin(); it != candidates_.end();) {
    const int id = it->first;
    Candidate& c = it->second;
    const Ray6 ray = state.segment(c.block);
    const auto m = by_id.find(id);
    const int n = c.particles.size();
    loglik.assign(static_cast<std::size_t>(n), -INFINITY);
    bool visible = false, gated_in = false;
    Eigen::Vector2d mean_uv(NAN, NAN);
    {
      LandmarkPrediction pm;
      if (predictRayHypothesis(cam, T, ray, c.particles.mean(), &pm) && inImage(cam, pm.uv, margin_px)) mean_uv = pm.uv;
    }
    for (int i = 0; i < n; ++i) {
      LandmarkPrediction pr;
      if (!predictRayHypothesis(cam, T, ray, c.particles.depths()[static_cast<std::size_t>(i)], &pr)) continue;
      if (!pr.uv.allFinite()) continue;
      if (inImage(cam, pr.uv, margin_px)) visible = true;
      if (m == by_id.end()) continue;
      const Eigen::Matrix2d S = blockInnovationCovariance(state, camera, c.block, pr, m->second->sigma);
      const Eigen::LLT<Eigen::Matrix2d> llt(S);
      if (llt.info() != Eigen::Success) continue;
      const Eigen::Vector2d z = llt.matrixL().solve(m->second->uv - pr.uv);
      const double chi2 = z.squaredNorm();
      if (chi2 <= gate_chi2) gated_in = true;
      const double log_det = 2.0 * std::log(llt.matrixL()(0, 0) * llt.matrixL()(1, 1));
      // log N(z; uv_i, S_i) up to the constant -log(2 pi), the same for every hypothesis.
      loglik[static_cast<std::size_t>(i)] = -0.5 * chi2 - 0.5 * log_det;
    }
    if (!visible) {
      ++it;
      continue;  // not predicted in the image: no attempt, nothing learnt
    }
    ++c.attempts;
    if (m != by_id.end()) ++out.measured;
    const bool matched = m != by_id.end() && gated_in && c.particles.reweight(loglik);
    if (matched) {
      ++out.matched;
    } else {
      ++c.failed;
    }
    const double mean = c.particles.mean(), var = c.particles.variance();
    if (matched && std::sqrt(var) < o_.convert_ratio * mean) {
      Eigen::Matrix<double, 3, 6> J;
      Eigen::Matrix3d Q;
      const Eigen::Vector3d p = rayToXyz(ray, mean, var, &J, &Q);
      state.transformBlock(c.block, p, J, xyz_kind);
      // The depth's own variance, independent of the rest of the state: P_pp += var h h^T.
      state.propagateBlock(c.block, p, Eigen::Matrix3d::Identity(), Q);
      out.converted.push_back({id, c.block, c.first_frame});
      it = candidates_.erase(it);
      continue;
    }
    if (c.failed >= o_.max_failed_matches || (o_.max_attempts > 0 && c.attempts >= o_.max_attempts)) {
      state.removeBlock(c.block);
      out.given_up.push_back(id);
      it = candidates_.erase(it);
      continue;
    }
    if (m != by_id.end()) out.occupied.push_back(m->second->uv);
    else if (mean_uv.allFinite()) out.occupied.push_back(mean_uv);
    ++it;
  }
  return out;
}

}  // namespace slam
