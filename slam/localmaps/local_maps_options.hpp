#pragma once
// Settings of MonoSLAM in bounded local maps (slam/localmaps/local_maps_estimator.hpp,
// docs/localmaps.md): how the global map is built and when a local map is closed.

#include "slam/monoslam/monoslam.hpp"

namespace slam {

struct LocalMapsOptions {
  enum class Method { Joined, BaseFrames };
  Method method = Method::Joined;
  /// A local map is closed when its mapped features (known-target points included) reach
  /// this; it is also each local filter's max_landmarks. Typical 100.
  int max_features = 100;
  /// Each local map's MonoSLAM (its max_landmarks is replaced by max_features).
  MonoSlamOptions filter;
  /// Chi-square (3 dof) gate on the difference of a re-observed feature's two estimates
  /// before they are fused (joined method). Typical 0.999.
  double fuse_gate_probability = 0.999;
};

}  // namespace slam
