#pragma once
// The global level of the local-map filters (docs/localmaps.md): base frames B_i (poses in the
// global frame B_0) and, for map joining, the features of the closed local maps, all with one
// joint covariance in error coordinates (the pose perturbation of DESIGN.md for a base frame,
// additive for a point). Local maps are appended through the linearised transformation into
// B_0, the base frame's uncertainty included, and a feature seen again in a later local map
// (same id) is fused with its earlier estimate by an exact constraint. Dense: O(n^2) memory
// and O(n^2 k) work for k fused features per join, n the global dimension.

#include <Eigen/Core>
#include <vector>

#include "slam/geometry/se3.hpp"

namespace slam {

/// What a closed local map hands on: its features as Euclidean points in its base frame B and
/// the camera pose in B at closing (the next base frame), with their joint covariance.
struct LocalMapSummary {
  SE3 T_bc;                       ///< camera pose in B when the map was closed
  std::vector<int> ids;           ///< feature ids (the measurements' ids)
  std::vector<Vec3> p_b;          ///< positions in B [m]
  std::vector<bool> known;        ///< known-target points (map 0 only)
  /// (6 + 3n) square: [pose error of T_bc ; p_b(0) ; ... ; p_b(n-1)], pose error
  /// [dp ; dtheta] with T_true = (R Exp(dtheta), t + dp) in B.
  Eigen::MatrixXd P;
};

/// Jacobians of joining (docs/localmaps.md sec. 3). A point of the local map, p_g = R_gb p_b + t_gb:
///   J_pg_Tgb = [I, -R_gb [p_b]x],  J_pg_pb = R_gb.
Vec3 localToGlobal(const SE3& T_gb, const Vec3& p_b, Eigen::Matrix<double, 3, 6>* J_pg_Tgb = nullptr,
                   Mat3* J_pg_pb = nullptr);
/// The next base frame, T_gc = T_gb T_bc:
///   J_Tgc_Tgb = [I, -R_gb [t_bc]x ; 0, R_bc^T],  J_Tgc_Tbc = [R_gb, 0 ; 0, I].
SE3 composeBaseFrame(const SE3& T_gb, const SE3& T_bc, Mat6* J_Tgc_Tgb = nullptr, Mat6* J_Tgc_Tbc = nullptr);
/// The camera carried from local map i into local map j through the global frame (the
/// base-frame method): T_bjc = T_gbj^-1 T_gbi T_bic, with the Jacobians of each input.
SE3 relocateCamera(const SE3& T_gbj, const SE3& T_gbi, const SE3& T_bic, Mat6* J_Tgbj = nullptr, Mat6* J_Tgbi = nullptr,
                   Mat6* J_Tbic = nullptr);

struct GlobalBaseFrame {
  int index = 0;    ///< B_index
  int parent = -1;  ///< the base frame of the local map it was closed from (-1 for B_0)
  int frame = 0;    ///< frame at which it was created
  double t = 0.0;   ///< its time [s]
  SE3 T_gb;         ///< pose in the global frame
  Mat6 P = Mat6::Zero();  ///< its marginal covariance (pose perturbation)
};

struct GlobalFeature {
  int id = -1;
  int map = 0;         ///< local map it was first joined from
  int maps_seen = 1;   ///< local maps it was fused from
  bool known = false;  ///< a known-target point
  Vec3 p_g = Vec3::Zero();
  Mat3 P = Mat3::Zero();
};

struct JoinReport {
  int appended = 0;  ///< features of the local map appended (new ids)
  int fused = 0;     ///< re-observed features fused with their earlier estimate
  int rejected = 0;  ///< re-observed features whose difference failed the chi-square(3) gate (dropped)
};

class GlobalMap {
 public:
  /// B_0 is the global frame itself: identity, zero covariance, at (frame, t).
  explicit GlobalMap(int frame = 0, double t = 0.0);

  int baseFrameCount() const { return static_cast<int>(poses_.size()); }
  int featureCount() const { return static_cast<int>(points_.size()); }
  int dim() const { return static_cast<int>(P_.rows()); }

  /// Append the base frame T_g(parent) T_rel, where T_rel's error covariance P_rel is
  /// independent of the map (it comes from a local map). Returns its index.
  int addBaseFrame(int parent, const SE3& T_rel, const Mat6& P_rel, int frame, double t);
  /// Map joining: the closed local map s on base frame `base` is transformed into the global
  /// frame and appended with its end pose as a new base frame (its index is *new_base);
  /// features whose id is already in the map are fused, gated at gate_probability (chi-square, 3 dof).
  JoinReport join(int base, const LocalMapSummary& s, int frame, double t, double gate_probability, int* new_base);

  const SE3& baseFramePose(int i) const { return poses_[static_cast<std::size_t>(i)].T; }
  GlobalBaseFrame baseFrame(int i) const;
  /// Joint covariance of base frames i and j (12 x 12, i first).
  Eigen::Matrix<double, 12, 12> jointCovariance(int i, int j) const;
  std::vector<GlobalBaseFrame> baseFrames() const;
  std::vector<GlobalFeature> features() const;
  const Eigen::MatrixXd& P() const { return P_; }

 private:
  struct Pose {
    SE3 T;
    int offset = 0;
    int parent = -1;
    int frame = 0;
    double t = 0.0;
  };
  struct Point {
    int id = -1;
    Vec3 p = Vec3::Zero();
    int offset = 0;
    int map = 0;
    int maps_seen = 1;
    bool known = false;
  };
  int findPoint(int id) const;

  std::vector<Pose> poses_;
  std::vector<Point> points_;
  Eigen::MatrixXd P_;
};

}  // namespace slam
