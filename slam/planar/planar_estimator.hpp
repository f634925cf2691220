#pragma once
// The planar SLAM filters behind the one estimator interface (slam::Estimator): the EKF-SLAM
// of planar_ekf_slam.hpp with its four linearisations (`ekf_slam`, `ideal_ekf`, `fej_ekf`,
// `oc_ekf`), the robocentric EKF (`robocentric_ekf`) and FastSLAM 2.0 (`fastslam`), fed by the
// event stream: odometry (a unicycle's BodyVelocity or a car's SpeedSteer, each held until the
// next sample) and RangeBearingScan returns with known association. docs/planar-slam.md, section 15.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "slam/estimator/estimator.hpp"
#include "slam/planar/data_association.hpp"
#include "slam/planar/fastslam.hpp"
#include "slam/planar/planar_ekf_slam.hpp"
#include "slam/planar/planar_observability.hpp"

namespace slam {

/// What unknown data association did over a run (docs/planar-slam.md, section 16), counted
/// against the returns' true ids, which the association itself never reads. A landmark the
/// filter creates is named after the true id of the return that started it when no landmark
/// has that name yet (a clutter return or a second landmark of one pole gets a name from
/// 1000000 on, which the scorer finds no truth for); `origin` below is that return's true id.
struct AssociationCounts {
  bool valid = false;      ///< set when association is not `known`
  long scans = 0;          ///< scans associated
  long returns = 0;        ///< returns in them (clutter included)
  long clutter = 0;        ///< of which clutter (no true id)
  long paired = 0;         ///< returns paired with a landmark of the map
  long correct = 0;        ///< of those, with one whose origin is the return's pole
  long wrong = 0;          ///< of those, a pole's return with another pole's (or clutter's) landmark
  long clutter_paired = 0; ///< of those, clutter fused into a landmark
  long new_landmarks = 0;  ///< returns that started a landmark
  long new_duplicates = 0; ///< of those, a pole that already had a landmark (a missed pairing)
  long new_clutter = 0;    ///< of those, clutter
  long dropped = 0;        ///< returns left unpaired but compatible with some landmark (not used)
  long dropped_clutter = 0;///< of those, clutter
  long removed = 0;        ///< tentative landmarks removed unconfirmed (AssociationOptions::confirm_hits)
  long removed_clutter = 0;///< of those, started by clutter
  long nodes = 0;          ///< JCBB search nodes over the run
  long node_limited = 0;   ///< scans whose JCBB search stopped at max_nodes
};

struct PlanarEstimatorOptions {
  enum class Filter { Ekf, Robocentric, FastSlam };
  Filter filter = Filter::Ekf;
  /// Filter::Ekf: where the Jacobians are taken (Ideal needs the truth hook).
  Linearisation linearisation = Linearisation::Standard;
  /// The vehicle the odometry describes: a unicycle (BodyVelocity: forward speed v_b.x, turn
  /// rate w_b.z; unicycleIncrement) or a car-like bicycle (SpeedSteer; bicycleIncrement).
  enum class Vehicle { Unicycle, Bicycle };
  Vehicle vehicle = Vehicle::Unicycle;
  double wheelbase = 4.0;         ///< bicycle: [m]; Bailey's 4 m
  /// Standard deviations of one odometry sample (not densities): forward speed [m/s] and turn
  /// rate [rad/s] (unicycle) or steer [rad] (bicycle). Q_d = J_d_u diag(sigma^2) J_d_u^T.
  double sigma_speed = 0.004;
  double sigma_turn_rate = 0.00523598775598299;
  double sigma_steer = 0.0523598775598299;
  /// Bicycle: scale the increment by exp(sigma_steer^2 / 2) (and Q_d by its square), an unbiased
  /// increment of the noisy steer (docs/planar-slam.md, section 13.3). Off by default.
  bool unbiased_increment = false;
  double sigma_range = 0.1;       ///< the filter's range noise [m]
  double sigma_bearing = 0.1;     ///< the filter's bearing noise [rad]
  Vec3 initial_pose = Vec3::Zero();        ///< [m, m, rad]
  Mat3 initial_covariance = Mat3::Zero();  ///< [m^2, m^2, rad^2]; zero: the start defines the frame
  FastSlamOptions fastslam;       ///< Filter::FastSlam: particles and resampling threshold
  /// Observability (the EKFs, robocentric included): from the scan at this time on [s], the Jacobians the filter
  /// used are stacked over the landmarks in the state then (PlanarObservabilityWindow);
  /// negative: off.
  double observability_from = -1.0;
  /// Data association of the returns (Filter::Ekf with a linearisation other than Ideal, whose
  /// truth Jacobians need true ids): `Known` takes the returns' ids and ignores clutter;
  /// NearestNeighbour and Jcbb use no id (slam/planar/data_association.hpp).
  AssociationOptions association;
};

/// The truth an Ideal filter linearises at: the true pose at time t (false: none there), and
/// the true landmarks indexed by id. A named truth hook (`ideal_linearisation`) of the factory.
struct PlanarTruthHook {
  std::function<bool(double t, Vec3* pose)> pose;
  const std::vector<Vec2>* landmarks = nullptr;
};

class PlanarSlamEstimator : public Estimator {
 public:
  /// Throws std::invalid_argument on bad options or an Ideal filter without a truth hook.
  /// rng: FastSLAM's draws (unused by the EKFs).
  PlanarSlamEstimator(const PlanarEstimatorOptions& options, Rng rng, PlanarTruthHook truth = {});
  ~PlanarSlamEstimator() override;

  std::string name() const override { return name_; }
  void advance(double t) override;
  bool process(const SensorEvent& event) override;
  std::optional<CameraEstimate> camera() const override;
  std::vector<LandmarkEstimate> landmarks() const override;
  std::optional<PlanarPoseEstimate> planarPose() const override;
  std::vector<PlanarLandmarkEstimate> planarLandmarks() const override;
  EstimatorFrameReport frameReport() const override { return report_; }
  EstimatorHealth health() const override;

  /// The current observability window (null before observability_from or without it).
  const PlanarObservabilityWindow* observability() const { return window_.get(); }
  /// Close the current window: a new one starts at the next scan, over the landmarks in the
  /// state then (the EKFs, world-frame and robocentric; FastSLAM records no Jacobians).
  void restartObservability();
  /// The association's counts so far (valid only with an association other than known).
  const AssociationCounts& associationCounts() const { return association_; }

 private:
  struct Filter;  // the filter behind, one of the three
  void propagateTo(double t);
  /// A scan's update Jacobians into the observability window, which (re)starts at this scan
  /// over the landmarks in the state when it is due.
  void recordObservability(double t, const std::vector<int>& landmark_ids, const std::vector<PlanarMeasurementJacobian>& H);
  PlanarTruth truthAt(double t, bool* ok) const;
  /// Unknown association: pair the scan's returns with the map's landmarks (or new ones) by
  /// options_.association, count the outcome against the true ids.
  void associateScan(const RangeBearingScan& scan, std::vector<RangeBearingObservation>* z);

  PlanarEstimatorOptions options_;
  std::string name_;
  PlanarTruthHook truth_;
  std::unique_ptr<Filter> filter_;
  double t_ = 0.0;
  Vec2 u_ = Vec2::Zero();  // the held odometry sample (speed, turn rate or steer)
  bool have_u_ = false;
  EstimatorFrameReport report_;
  std::string divergence_;
  std::unique_ptr<PlanarObservabilityWindow> window_;
  bool window_restart_ = false;
  AssociationCounts association_;
  std::unordered_map<int, int> origin_;  // landmark name -> true id of the return that started it (-1 clutter)
  int next_name_ = 1000000;              // names of landmarks whose return's true id is taken or absent
  struct Tentative {
    long first_scan = 0;
    int hits = 1;
  };
  std::unordered_map<int, Tentative> tentative_;  // unconfirmed landmarks by name
};

}  // namespace slam
