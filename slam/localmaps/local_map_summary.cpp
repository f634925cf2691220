#include "slam/localmaps/local_map_summary.hpp"

#include <Eigen/Dense>

#include "slam/monoslam/constant_velocity.hpp"

namespace slam {

LocalMapSummary summariseLocalMap(const MonoSlam& map, bool converged_only) {
  LocalMapSummary s;
  const EkfState& st = map.state();
  const Vec13 xc = st.segment(map.cameraBlock());
  s.T_bc = cameraPose(xc);
  struct Part {
    int offset, size;
    Eigen::MatrixXd J;
  };
  std::vector<Part> parts;
  parts.push_back({st.block(map.cameraBlock()).offset, 7, poseErrorJacobian(xc.segment<4>(CameraStateIndex::q))});
  for (const LandmarkEstimate& e : map.landmarks()) {
    if (!e.euclidean || !(e.known || e.converged || !converged_only)) continue;
    const BlockId b = map.featureBlock(e.id);
    Eigen::Vector3d p;
    Eigen::MatrixXd J;
    if (!landmarkModel(e.kind).toEuclidean(st.segment(b), &p, &J)) continue;
    s.ids.push_back(e.id);
    s.p_b.push_back(p);
    s.known.push_back(e.known);
    parts.push_back({st.block(b).offset, st.block(b).size, J});
  }
  // P = J P_sub J^T over the rows of the parts only.
  std::vector<int> idx;
  int rows = 0;
  for (const Part& p : parts) {
    for (int i = 0; i < p.size; ++i) idx.push_back(p.offset + i);
    rows += static_cast<int>(p.J.rows());
  }
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(rows, static_cast<Eigen::Index>(idx.size()));
  int r = 0, c = 0;
  for (const Part& p : parts) {
    J.block(r, c, p.J.rows(), p.size) = p.J;
    r += static_cast<int>(p.J.rows());
    c += p.size;
  }
  const Eigen::MatrixXd Psub = st.P()(idx, idx);
  s.P = J * Psub * J.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  return s;
}

}  // namespace slam
