#pragma once
// A MonoSLAM local map reduced to what the global level needs (docs/localmaps.md sec. 2): the
// camera pose and the map's Euclidean features in the map's own frame (its base frame), with
// their joint covariance mapped from the filter's parametrizations by their Jacobians.

#include "slam/localmaps/global_map.hpp"
#include "slam/monoslam/monoslam.hpp"

namespace slam {

/// The camera pose (pose perturbation) and the features that are Euclidean and either
/// converged (MonoSlamOptions::converged_ratio) or known-target points, in id order, with
/// P = J P_filter J^T, J the pose-error Jacobian of (r, q) and each feature's toEuclidean.
/// converged_only false: every Euclidean feature.
LocalMapSummary summariseLocalMap(const MonoSlam& map, bool converged_only = true);

}  // namespace slam
