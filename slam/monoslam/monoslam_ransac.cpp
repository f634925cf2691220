// MonoSLAM's 1-point RANSAC update (MonoSlamOptions::UpdateMethod::OnePointRansac): the
// frame's measurements as candidates of slam::onePointRansacUpdate, each predicted from the
// camera and feature blocks of whichever state the algorithm asks about (the prior, a
// hypothesis, the state after the low-innovation update). docs/ekf.md, "1-point RANSAC".
#include "slam/monoslam/monoslam.hpp"

namespace slam {

UpdateReport MonoSlam::updateOnePointRansac(const std::vector<Measurement>& z, const std::vector<int>& ids,
                                            const std::vector<const FeatureMeasurement*>& meas,
                                            const UpdateOptions& uo) {
  const MeasurementPredictor predict = [&](const EkfState& s, int k, bool jacobians, Measurement* m) {
    const std::size_t i = static_cast<std::size_t>(k);
    const MapFeature& f = features_.at(ids[i]);
    const auto xc = s.segment(camera_block_);
    CameraPoseQ T;
    T.r_wc = xc.segment<3>(CameraStateIndex::r);
    T.q_wc = xc.segment<4>(CameraStateIndex::q);
    LandmarkPrediction pr;
    if (!landmarkModel(f.kind).predict(cam_, T, s.segment(f.block), &pr)) return false;
    m->innovation = meas[i]->uv - pr.uv;
    m->R = z[i].R;
    m->tag = ids[i];
    if (jacobians) m->H = {{camera_block_, 0, pr.J_uv_cam}, {f.block, 0, pr.J_uv_x}};
    return true;
  };
  const OnePointRansacReport rr =
      onePointRansacUpdate(state_, static_cast<int>(z.size()), predict, options_.ransac, uo, ransac_rng_);
  report_.hypotheses = rr.hypotheses;
  UpdateReport ur;
  ur.ok = rr.ok;
  ur.accepted = rr.low_innovation + rr.rescued;
  ur.gated = rr.rejected;
  ur.nis = rr.nis;
  ur.nis_dof = rr.nis_dof;
  ur.accepted_flags = rr.accepted_flags;
  return ur;
}

}  // namespace slam
