// The kind <-> name map and the shared, stateless model instances.
#include "slam/landmarks/landmark_model.hpp"

#include <cassert>

#include "slam/landmarks/anchored_inverse_scaling.hpp"
#include "slam/landmarks/inverse_depth.hpp"
#include "slam/landmarks/inverse_scaling.hpp"
#include "slam/landmarks/xyz_point.hpp"

namespace slam {

std::string landmarkKindName(LandmarkKind k) {
  switch (k) {
    case LandmarkKind::InverseScaling: return "inverse_scaling";
    case LandmarkKind::InverseDepth: return "inverse_depth";
    case LandmarkKind::Xyz: return "xyz";
    case LandmarkKind::AnchoredInverseScaling: return "anchored_inverse_scaling";
  }
  assert(false && "landmarkKindName: unknown kind");
  return "unknown";
}

const LandmarkModel& landmarkModel(LandmarkKind k) {
  static const InverseScalingModel inverse_scaling;
  static const InverseDepthModel inverse_depth;
  static const XyzModel xyz;
  static const AnchoredInverseScalingModel anchored_inverse_scaling;
  switch (k) {
    case LandmarkKind::InverseScaling: return inverse_scaling;
    case LandmarkKind::InverseDepth: return inverse_depth;
    case LandmarkKind::Xyz: return xyz;
    case LandmarkKind::AnchoredInverseScaling: return anchored_inverse_scaling;
  }
  assert(false && "landmarkModel: unknown kind");
  return xyz;
}

}  // namespace slam
