#pragma once
// MonoSLAM's partially initialised features (Davison 2007, sec. 3.5): each is a viewing ray
// [r0 ; h] kept as a 6-number block of the EKF state, correlated with the camera it came from,
// and a DepthParticles distribution along it that the filter keeps outside the state. Each
// frame the measurement of a candidate reweights its hypotheses through their own innovation
// covariances; a narrow distribution becomes an XYZ block, a candidate that keeps failing to
// match is given up. The measurement never updates the EKF while the feature is a candidate.
// docs/landmarks.md, section 7; docs/monoslam.md.

#include <Eigen/Core>
#include <map>
#include <vector>

#include "slam/core/frame.hpp"
#include "slam/ekf/ekf_state.hpp"
#include "slam/geometry/pinhole.hpp"
#include "slam/landmarks/particle_depth.hpp"

namespace slam {

/// Counters of feature initialisation over a run (cumulative), for every parametrization: what
/// summary.json reports as "feature_init".
struct FeatureInitCounts {
  bool valid = false;       ///< set by a filter that counts (MonoSLAM)
  int started = 0;          ///< features started: particle candidates, or undelayed map features
  int lost_in_init = 0;     ///< started features given up or deleted (failed matches) before their first EKF update
  int given_up = 0;         ///< particle candidates given up (failed matches, attempts, no hypothesis left)
  int converted = 0;        ///< particle candidates converted to XYZ map features
  int first_updates = 0;    ///< features that reached a first accepted EKF update
  long first_update_frames = 0;  ///< sum over those of (frame of first update - frame first seen)
};

/// The block tag of a candidate's ray in the EKF state.
constexpr int kParticleRayKind = -3;

class ParticleCandidates {
 public:
  struct Candidate {
    BlockId block = -1;       ///< the ray [r0 ; h]
    DepthParticles particles;
    int first_frame = 0;      ///< frame whose pixel defined the ray
    int attempts = 0;         ///< frames it was predicted visible (a match was attempted)
    int failed = 0;           ///< of those, without an accepted measurement
    explicit Candidate(const ParticleDepthOptions& o) : particles(o) {}
  };
  struct Converted {
    int id = -1;
    BlockId block = -1;  ///< now an XYZ block
    int first_frame = 0;
  };
  struct Outcome {
    std::vector<Converted> converted;
    std::vector<int> given_up;
    std::vector<Eigen::Vector2d> occupied;  ///< a pixel per remaining visible candidate (its grid cell is taken)
    int measured = 0;                       ///< candidates with a measurement this frame
    int matched = 0;                        ///< of those, inside some hypothesis' gate
  };

  explicit ParticleCandidates(const ParticleDepthOptions& o = {}) : o_(o) {}

  /// A new candidate from pixel uv (sd sigma_px) seen from the camera block's current pose T:
  /// the ray block is added with P_rr = J_cam P_cc J_cam^T + sigma^2 J_uv J_uv^T, P_r* = J_cam P_c*.
  void add(EkfState& state, BlockId camera, const Pinhole& cam, const CameraPoseQ& T, int id,
           const Eigen::Vector2d& uv, double sigma_px, int frame);

  /// One frame, after the EKF update of the map: reweight every visible candidate by its
  /// measurement, convert narrow ones to XYZ blocks (block tag xyz_kind), give up failures
  /// (their blocks removed). gate_chi2: the 2-dof individual-compatibility threshold; a
  /// measurement outside every hypothesis' gate counts as a failed match.
  Outcome update(EkfState& state, BlockId camera, const Pinhole& cam, const CameraPoseQ& T,
                 const std::map<int, const FeatureMeasurement*>& by_id, double gate_chi2, double margin_px,
                 int xyz_kind);

  /// Remove a candidate (its block too). False for an unknown id.
  bool remove(EkfState& state, int id);

  bool has(int id) const { return candidates_.count(id) > 0; }
  int size() const { return static_cast<int>(candidates_.size()); }
  const Candidate* find(int id) const;
  const ParticleDepthOptions& options() const { return o_; }

 private:
  ParticleDepthOptions o_;
  std::map<int, Candidate> candidates_;  // by feature id: ordered, deterministic
};

/// S = J_cam P_cc J_cam^T + J_cam P_cx J_x^T + (.)^T + J_x P_xx J_x^T + sigma^2 I of a
/// measurement predicted as pr of the block `feature`, from the camera's (r, q) and the
/// feature's blocks of P only.
Eigen::Matrix2d blockInnovationCovariance(const EkfState& state, BlockId camera, BlockId feature,
                                          const LandmarkPrediction& pr, double sigma);

}  // namespace slam
