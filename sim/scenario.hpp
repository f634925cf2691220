#pragma once
// The scenario model: everything a scenario file says, as plain structs with defaults.
// sim/scenario_loader.hpp fills it from YAML and validates it; the engine (world,
// trajectories, sensor) reads only these structs. Units are SI and radians here even where
// the YAML key is in degrees or millimetres (the loader converts).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "slam/bot/tracker_bank.hpp"
#include "slam/classify/feature_classifier.hpp"
#include "slam/detection/moving_object_mask.hpp"
#include "slam/frontend/feature_frontend.hpp"
#include "slam/geometry/pinhole.hpp"
#include "slam/localmaps/local_maps_options.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "slam/monoslambot/monoslambot.hpp"
#include "slam/planar/bailey_loop.hpp"
#include "sim/planar/pure_pursuit.hpp"
#include "slam/planar/data_association.hpp"
#include "slam/planar/fastslam.hpp"
#include "slam/planar/huang_circle.hpp"
#include "slam/vislam/vislam_ekf.hpp"

namespace sim {

/// Where a value came from in the scenario file, for messages after loading.
struct SourceMark {
  int line = 0;    ///< 1-based line, 0 if unknown
  int column = 0;  ///< 1-based column
};

/// A position with an orientation given as yaw, pitch, roll of the camera body.
/// Orientation convention (docs/scenario-format.md): a body frame B with x forward, y left,
/// z up; R_wb = Rz(yaw) Ry(-pitch) Rx(roll) (pitch > 0 looks up); the camera frame C
/// (x right, y down, z forward) is fixed in B: z_c = x_b, x_c = -y_b, y_c = -z_b.
struct PoseKey {
  double t = 0.0;                        ///< time of the key [s] (waypoints only)
  Eigen::Vector3d position{0, 0, 1.5};   ///< [m], world frame
  double yaw = 0.0;                      ///< [rad]
  double pitch = 0.0;                    ///< [rad]
  double roll = 0.0;                     ///< [rad]
};

/// Base trajectory of the camera (before hand-shake).
struct TrajectoryConfig {
  enum class Type { Static, Linear, Orbit, Waypoints, Body };
  Type type = Type::Static;
  // static / linear: start pose; orientation from yaw/pitch/roll or look_at.
  PoseKey start;                           ///< start pose (position [m], angles [rad])
  std::optional<Eigen::Vector3d> look_at;  ///< if set, orientation looks at this point [m] (static, linear: fixed at start)
  Eigen::Vector3d velocity{0, 0, 0};       ///< linear: constant velocity [m/s], world frame
  // orbit: circle around center at given radius and height, looking at center.
  Eigen::Vector3d center{0, 0, 1.0};  ///< orbit centre [m]
  double radius = 2.0;                ///< orbit radius [m]
  double height = 1.5;                ///< orbit camera height z [m]
  double angular_rate = 0.2;          ///< orbit rate [rad/s], positive counter-clockwise seen from above
  double start_angle = 0.0;           ///< orbit start angle [rad] of the camera around the centre
  // waypoints: natural cubic spline through the keys (positions and angles), C2 in time.
  std::vector<PoseKey> waypoints;
  // body: the camera rides a Box2D moving object.
  std::string body;                   ///< name of the moving object the camera rides
  Eigen::Vector3d mount_offset{0, 0, 1.5};  ///< camera position in the object's frame (x forward, z up) [m]
  double mount_pitch = 0.0;           ///< camera pitch on its mount [rad]
};

/// Perturbation composed on the camera side of the base pose: the band-limited hand-shake
/// (sinusoids) or a motion drawn from MonoSLAM's constant-velocity process model.
struct JitterConfig {
  enum class Type {
    Sinusoids,     ///< smooth band-limited hand-shake (sim/jitter.hpp)
    ProcessModel,  ///< white acceleration impulses per frame (sim/process_motion.hpp)
  };
  Type type = Type::Sinusoids;
  // process_model: the same numbers and meaning as estimator.process_noise (the velocity
  // impulse of one frame interval dt has sd linear_acc * dt per axis).
  double linear_acc = 0.0;   ///< sd of the per-frame linear acceleration [m/s^2]; typical 0.05-0.2
  double angular_acc = 0.0;  ///< sd of the per-frame angular acceleration [rad/s^2]; typical 0.02-0.1
  // sinusoids:
  double translation_rms = 0.0;  ///< RMS per axis of the translation jitter [m] (YAML: translation_mm)
  double rotation_rms = 0.0;     ///< RMS per axis of the rotation-vector jitter [rad] (YAML: rotation_deg)
  double band_low = 0.5;         ///< lower edge of the frequency band [Hz]
  double band_high = 5.0;        ///< upper edge of the frequency band [Hz]
  int components = 64;           ///< sinusoids per axis (stratified over the band)
};

struct CameraConfig {
  slam::Pinhole intrinsics;   ///< fx, fy, cx, cy [px], width, height [px]
  double frame_rate = 30.0;   ///< frames per second [Hz]
  TrajectoryConfig trajectory;
  JitterConfig jitter;
};

/// A vertical wall: a segment on the ground plane extruded to a height.
struct WallConfig {
  std::string name;
  Eigen::Vector2d from{0, 0};  ///< [m]
  Eigen::Vector2d to{1, 0};    ///< [m]
  double height = 2.5;         ///< [m]
  double thickness = 0.1;      ///< [m]
};

/// Footprint on the ground plane of an obstacle or object.
struct Footprint {
  enum class Shape { Box, Circle };
  Shape shape = Shape::Box;
  Eigen::Vector2d size{0.5, 0.5};  ///< box: full extents along the body's x and y [m]
  double radius = 0.3;             ///< circle radius [m]
  double height = 1.0;             ///< vertical extent from the ground [m]
};

struct ObstacleConfig {
  std::string name;
  Footprint footprint;
  Eigen::Vector2d position{0, 0};  ///< [m]
  double yaw = 0.0;                ///< [rad]
};

/// Behaviour of a moving object on the ground plane.
struct BehaviourConfig {
  enum class Type { ConstantVelocity, Waypoints, RandomWalk, Bounce };
  Type type = Type::ConstantVelocity;
  Eigen::Vector2d velocity{0.5, 0};   ///< constant_velocity, bounce: (initial) velocity [m/s]
  std::vector<Eigen::Vector2d> waypoints;  ///< waypoints: points to visit [m]
  double speed = 1.0;                 ///< waypoints, random_walk: walking speed [m/s]
  bool loop = true;                   ///< waypoints: start again after the last point
  double heading_noise = 0.5;         ///< random_walk: heading diffusion [rad/sqrt(s)]
  /// constant_velocity, waypoints, random_walk: the object stands still until this time [s]
  /// (0: moves from the start); a static object that starts to move.
  double start_after = 0.0;
  /// constant_velocity, waypoints, random_walk: largest acceleration of the object [m/s^2]
  /// (a walking person: 1-3); the command is reached at no more than this and the object
  /// brakes or turns before what is ahead instead of being stopped by a contact. 0: off, the
  /// command is applied at once and contacts stop the object within a step.
  double max_accel = 0.0;
};

struct ObjectConfig {
  std::string name;
  Footprint footprint;
  Eigen::Vector2d position{0, 0};  ///< start position [m]
  double yaw = 0.0;                ///< start heading [rad]
  BehaviourConfig behaviour;
  int feature_count = 20;          ///< feature points on the object's lateral surface
  bool fixed_rotation = true;      ///< Box2D fixedRotation: collisions do not spin the object
  double density = 50.0;           ///< [kg/m^2] Box2D density
};

/// A generator of static points, or an explicit list.
struct PointSetConfig {
  enum class Where { Explicit, Walls, Obstacles, Ground, Volume };
  Where where = Where::Explicit;
  std::vector<Eigen::Vector3d> points;  ///< explicit points [m]
  int count = 0;                        ///< generated points
  Eigen::Vector3d min{-1, -1, 0};       ///< ground/volume: region [m] (ground uses x, y)
  Eigen::Vector3d max{1, 1, 2};
};

struct PhysicsConfig {
  int substeps = 8;              ///< Box2D steps per camera frame (step = 1 / (frame_rate * substeps))
  int velocity_iterations = 8;   ///< Box2D solver velocity iterations
  int position_iterations = 3;   ///< Box2D solver position iterations
};

/// A known target: static points whose positions the estimator is given (with a prior of
/// sd `sigma` per axis, drawn around the truth) to fix frame and scale, as MonoSLAM does.
/// They must be in view at the start.
struct TargetConfig {
  std::vector<Eigen::Vector3d> points;  ///< [m]; ids 0 .. n-1, before every other point
  double sigma = 1e-3;                  ///< prior sd per axis [m] (YAML: sigma_mm)
};

struct WorldConfig {
  /// Every run uses run 0's points (static ones and those on objects), so that a feature id
  /// is the same physical point in every run of a batch (what per-feature statistics such
  /// as `slambot observe`'s need); noise, jitter and object behaviours still vary by run.
  bool fixed_map = false;
  TargetConfig target;
  std::vector<PointSetConfig> points;
  std::vector<WallConfig> walls;
  std::vector<ObstacleConfig> obstacles;
  std::vector<ObjectConfig> objects;
  PhysicsConfig physics;
};

struct SensorConfig {
  /// `projection`: pinhole projections of the world's points with Gaussian noise and the
  /// true ids. `image`: frames rendered off-screen (render::GlRenderer) and tracked by the
  /// image front end (slam::FrontEnd), whose own ids the estimator associates; the known
  /// target stays a projected fiducial (docs/image-mode.md).
  enum class Type { Projection, Image };
  Type type = Type::Projection;
  /// Image mode: the front end's settings. Its pixel_sigma_px and default_search_radius_px
  /// are not scenario settings: the estimator factory gives the front end `pixel_sigma` and
  /// `search_radius` below, the one place each is kept.
  slam::FrontEndOptions frontend;
  /// Image mode: radius of the search window of a feature the map does not predict
  /// (candidates, tracked moving features), centred on its last pixel moved by the predicted
  /// camera rotation [px].
  double search_radius = 12.0;
  double texels_per_m = 64.0;   ///< image mode: texel density of the procedural textures [1/m]
  /// Image mode: which cue keeps moving features out of the map (docs/detection.md, section
  /// 6). `geometric`: the estimator's own (MONOSLAMBOT's classifier; none for `monoslam`), as
  /// before; `mask`: the moving-object mask alone (estimator `monoslam`); `both`: the mask in
  /// front of MONOSLAMBOT's classifier.
  enum class MovingCue { Geometric, Mask, Both };
  MovingCue moving_cue = MovingCue::Geometric;
  /// Image mode: the moving-object mask's settings (YAML sensor.moving_mask). Computed when
  /// moving_cue is not `geometric`, or with `geometric` when the section is given (then scored
  /// but not used).
  bool moving_mask_given = false;
  slam::detection::MovingObjectMaskOptions moving_mask;
  /// The pose the mask's motion compensation uses: the estimator's (false) or the true camera
  /// (true, YAML moving_mask.pose: true_camera; a truth hook named "mask_true_camera").
  bool mask_true_camera = false;
  /// First frame whose mask is scored against the id buffer (the model learns before it).
  int mask_score_from_frame = 30;
  /// Consecutive frames inside the mask before a track is called moving (slam::ActiveSearchOptions::mask_frames).
  int mask_frames = 3;
  bool movingMaskOn() const { return type == Type::Image && (moving_cue != MovingCue::Geometric || moving_mask_given); }
  double margin = 0.0;          ///< pixels inside the image border that count as outside [px]
  double min_depth = 0.1;       ///< [m]
  double max_depth = 50.0;      ///< [m]
  bool occlusion = true;        ///< solids hide the points behind them
  /// Measurement noise per axis [px]; in image mode the sd the front end claims for its
  /// measurements (and the known target's projection noise).
  double pixel_sigma = 1.0;
  double dropout = 0.0;         ///< probability that a visible point gives no measurement
  double outlier_rate = 0.0;    ///< probability that a measurement is replaced by a uniform pixel
  double outlier_radius = 0.0;  ///< [px] 0: the outlier's pixel uniform over the image; r: uniform within r of the true projection
  /// Sensor id of the camera in the event stream (`sensors:` list; `sensor:` is camera 0).
  int id = 0;
  /// A rectified stereo pair (YAML: `stereo:` in the camera's section; docs/sensors.md): the
  /// scenario's camera is the left one, the right one has the same intrinsics and sits
  /// `baseline` along the left camera's x axis. Each frame then also gives a slam::StereoFrame
  /// of [uL vL uR vR], after the mono frame of the left camera, with the same sensor id.
  struct Stereo {
    double baseline = 0.54;         ///< [m] (KITTI's is 0.54)
    double min_disparity = 0.0;     ///< uL - uR of the true projections below this is not seen [px]
  };
  std::optional<Stereo> stereo;
};

/// A strapdown IMU rigidly mounted on the camera (docs/sensors.md): specific force and angular
/// rate of the IMU frame I, from the camera trajectory's exact derivatives, with white noise and
/// random-walk biases in the continuous-time densities of the Kalibr / OpenVINS convention.
struct ImuConfig {
  int id = 1;                   ///< sensor id in the event stream (default: 1, 2, ... in list order)
  /// `inertial`: specific force and angular rate (slam::ImuSample). `velocity`: the IMU frame's
  /// linear and angular velocity in its own frame (slam::BodyVelocity), the form of the
  /// KITTI-based visual-inertial course data, with white noise of density
  /// velocity_noise_density (linear) and gyro_noise_density (angular, plus the gyro bias).
  enum class Output { Inertial, Velocity };
  Output output = Output::Inertial;
  double velocity_noise_density = 0.015;  ///< linear velocity white noise [m/s/sqrt(Hz)]; discrete sd = density sqrt(rate) (0.047 m/s at 10 Hz)
  double rate_hz = 200.0;       ///< samples per second [Hz]; samples at t = k / rate_hz
  double accel_noise_density = 2.0e-3;   ///< white noise [m/s^2/sqrt(Hz)]; discrete sd = density sqrt(rate)
  double gyro_noise_density = 1.6968e-4; ///< white noise [rad/s/sqrt(Hz)]
  double accel_random_walk = 3.0e-3;     ///< bias random walk [m/s^3/sqrt(Hz)]; step sd = value sqrt(1/rate)
  double gyro_random_walk = 1.9393e-5;   ///< bias random walk [rad/s^2/sqrt(Hz)]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< bias at t = 0 [m/s^2]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< bias at t = 0 [rad/s]
  /// Mount: p_c = R_ci p_i + t_ci (IMU frame to camera frame). t_ci: the IMU origin in the
  /// camera frame [m]; R_ci = Exp(rotation) (YAML: mount.rotation_deg, a rotation vector).
  Eigen::Vector3d t_ci = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_ci = Eigen::Matrix3d::Identity();
  double gravity = 9.80665;     ///< magnitude of gravity, along -z of the world [m/s^2]
};

/// Bearing-only trackers of the moving features (docs/bot.md). Which features are moving
/// comes from the truth labels (`oracle`, `monoslam` with trackers) or from the classifier
/// (`monoslambot`); with `known_camera` the classifier's rays come from the true camera too.
struct TrackerConfig {
  /// Unset: the estimator type decides (sim::resolveEstimatorConfig): on for `bot`,
  /// `monoslambot` and `oracle`, off for `monoslam` (which maps every feature).
  std::optional<bool> enabled;
  /// Where the ego-motion comes from: the true camera (`known_camera`, as in the simulated
  /// results of the method's authors) or the MonoSLAM estimate with its covariance
  /// (`slam_camera`, which then maps only the static features).
  enum class EgoMotion { KnownCamera, SlamCamera };
  /// Unset: `known_camera` for `bot` (it has no SLAM), `slam_camera` otherwise.
  std::optional<EgoMotion> ego_motion;
  /// `prior`: the documented prior means (w = inverse_depth_mean, v = 0). `truth_sampled`:
  /// the means of w and v drawn around the truth with the prior's sd (stream "tracker_init"),
  /// so that the truth is a sample of the prior and NEES is chi-square from the first frame;
  /// the testbed's device for consistency experiments, named so because it uses the truth.
  enum class Init { Prior, TruthSampled };
  Init init = Init::Prior;
  slam::TrackerBankOptions bank;
};

/// The estimator a run feeds and its settings (`slambot run`, `slambot mc`).
struct EstimatorConfig {
  /// `monoslam`: the MonoSLAM EKF, every feature mapped; `monoslambot`: every new
  /// feature classified, static ones mapped, moving ones tracked; `oracle`: the same with
  /// the truth labels in place of the classifier; `bot`: trackers only, on the known camera
  /// (no SLAM, no camera estimate); `dead_reckoning`: the constant-velocity camera alone, the
  /// known target fused during `dead_reckoning_target_frames`, then prediction only (the
  /// baseline of every SLAM figure); `vislam`: the visual-inertial EKF on SE(3) on the stereo
  /// pair and a velocity-output IMU (docs/vislam.md), in the mode of `vislam.mode`.
  /// The planar robot's filters (a scenario with `robot:`; docs/planar-slam.md): `ekf_slam`
  /// (standard EKF-SLAM), `ideal_ekf` (Jacobians at the truth, the consistency reference),
  /// `fej_ekf` (first-estimates Jacobians), `oc_ekf` (observability-constrained),
  /// `robocentric_ekf`, `fastslam` (FastSLAM 2.0, `fastslam` options).
  enum class Type { MonoSlam, Bot, MonoSlamBot, Oracle, DeadReckoning, Vislam, EkfSlam, IdealEkf, FejEkf, OcEkf,
                    RobocentricEkf, FastSlam };
  Type type = Type::MonoSlam;
  slam::MonoSlamOptions monoslam;
  TrackerConfig trackers;
  /// MONOSLAMBOT's own settings, from the YAML section estimator.classifier
  /// (docs/classification.md): `classifier` (the test), `retest_inconsistent` (`retest`),
  /// `correlated_rays` (`correlated`; the factory uses it only with the SLAM camera),
  /// `keyframe_baseline`, `max_keyframes`. Its `slam` and `trackers` members are not read:
  /// the factory takes them from `monoslam` and `trackers.bank`, which every type shares.
  slam::MonoSlamBotOptions monoslambot;
  /// MonoSlamOptions::consistency_window of the re-test watch (estimator.classifier.
  /// consistency_window); unset: 8 for `monoslambot` (sim::resolveEstimatorConfig), off for
  /// the other types.
  std::optional<int> consistency_window;
  /// `monoslam` only: MonoSLAM in bounded local maps with a global map (YAML
  /// estimator.local_maps: {method: joined | base_frames, max_features: N}; docs/localmaps.md).
  /// Its `filter` member is not read: the factory takes it from `monoslam`. Unset: one map.
  std::optional<slam::LocalMapsOptions> local_maps;
  /// `dead_reckoning`: frames at the start whose known-target measurements are fused (YAML
  /// estimator.dead_reckoning.target_frames; typical 30).
  int dead_reckoning_target_frames = 30;
  /// `vislam`: the filter's settings (YAML estimator.vislam). Its W is the process-noise rate
  /// of the body twist; unset (`vislam_W_given` false): matched to the velocity IMU's noise
  /// densities, W = diag(velocity_noise_density^2 I, gyro_noise_density^2 I).
  slam::VislamOptions vislam;
  bool vislam_W_given = false;
  /// `fastslam`: particles and resampling threshold (YAML estimator.fastslam); its initial pose
  /// and sensor noise come from the scenario's robot.
  slam::FastSlamOptions fastslam;
  /// Planar filters: the observability window's start [s] (YAML estimator.observability_from_s;
  /// negative: off). `slambot observe` sets it.
  double observability_from = -1.0;
  /// Planar EKF-SLAM types: data association of the returns (YAML estimator.association;
  /// default known: the returns' ids; docs/planar-slam.md, section 16).
  slam::AssociationOptions association;
  /// Prior of the initial camera state, centred on a draw around the true state (stream
  /// "filter_init"), so that the filter starts consistent.
  double init_sigma_position = 1e-3;          ///< [m] (YAML: sigma_position_mm)
  double init_sigma_orientation = 1e-3;       ///< [rad] (YAML: sigma_orientation_deg)
  double init_sigma_velocity = 0.1;           ///< [m/s]
  double init_sigma_angular_velocity = 0.1;   ///< [rad/s] (YAML: sigma_angular_velocity_deg)
};

/// The YAML name of an estimator type: "monoslam", "monoslambot", "oracle", "bot".
const char* estimatorTypeName(EstimatorConfig::Type t);

/// True for the estimator types of the planar robot.
bool isPlanarEstimator(EstimatorConfig::Type t);

/// The most frames a scenario may have (duration x frame_rate + 1): 92.6 hours at 30 Hz.
constexpr double kMaxFrames = 1e7;
/// The highest IMU rate [Hz] and the most samples per IMU (duration x rate_hz + 1): 92.6 hours
/// at 300 Hz, about 10 GB of imu.csv and imu_truth.csv.
constexpr double kMaxImuRateHz = 1e4;
constexpr double kMaxImuSamples = 1e8;

/// A planar robot on a course (YAML `robot:`; docs/planar-slam.md, section 15): its truth, its
/// odometry and its range-bearing returns come from one of the course generators of slam/planar
/// (Huang's circles, Bailey's loop), one frame per range-bearing scan; the landmarks have ids
/// 0 .. n-1. The robot's pose is scored as x, y and heading (3 dof), the landmarks as x, y (2 dof).
struct PlanarConfig {
  enum class Course { HuangCircle, BaileyLoop };
  Course course = Course::HuangCircle;
  /// huang_circle: the unicycle's commanded velocities, landmarks, odometry and sensor noise
  /// (`steps` is set from the scenario's duration: floor(duration / dt)).
  slam::HuangCircleConfig huang;
  /// bailey_loop: the car-like vehicle on the waypoint loop, its controls' and sensor's noise.
  slam::BaileyLoopConfig bailey;
  /// Odometry sensor id of the event stream (BodyVelocity or SpeedSteer) and the range-bearing
  /// scanner's.
  int odometry_id = 1;
  int range_bearing_id = 0;
  /// Where the truth comes from: the generator's motion model (`generator`), or a Box2D body
  /// (sim/planar/robot_body.hpp) driven by the commanded controls among `walls` and `obstacles`
  /// (`box2d`): with nothing in the way the same path, bit for bit; a collision stops it.
  bool box2d = false;
  double radius = 0.3;          ///< box2d: the robot's disc radius [m]
  int substeps = 8;             ///< box2d: Box2D steps per control step
  std::vector<WallConfig> walls;
  std::vector<ObstacleConfig> obstacles;
  /// box2d: moving objects in the robot's Box2D world (YAML robot.objects, the keys of
  /// world.objects without `features`): they move by the same behaviours as the camera
  /// scenarios' objects (sim/physics_bodies.hpp), collide with the robot and, with `sensor`,
  /// occlude its returns. Not landmarks: no estimator is told about them.
  std::vector<ObjectConfig> objects;
  /// false (YAML robot.objects_collide): the objects pass through the robot but still block its
  /// rays, the control that separates occlusion from being pushed.
  bool objects_collide = true;
  /// The range-bearing sensor as a model of its own (YAML robot.sensor, truth: box2d only;
  /// sim/planar/range_bearing_sensor.hpp): the landmarks are Box2D poles, seen in a field of view
  /// and range, occluded by ray casts, with noise, dropout and clutter. Unset: the course
  /// generator's returns (every landmark in range, no occlusion, dropout or clutter).
  struct Sensor {
    double min_range = 0.5, max_range = 5.0;  ///< [m]
    double fov = 6.283185307179586;           ///< full field of view [rad] (YAML fov_deg)
    double sigma_range = 0.1;                 ///< [m]
    double sigma_bearing = 0.0872664625997165;  ///< [rad] (YAML sigma_bearing_deg)
    double dropout = 0.0;                     ///< probability a visible pole gives no return
    double clutter = 0.0;                     ///< mean clutter returns per scan (id -1)
    bool occlusion = true;
    double pole_radius = 0.1;                 ///< [m]
  };
  std::optional<Sensor> sensor;
  /// bailey_loop: who steers the truth (YAML robot.driver): Bailey's steering toward the
  /// waypoints, or pure pursuit round the course path (robot.pursuit; sim/planar/pure_pursuit.hpp),
  /// whose commands then go into bailey.commands. `drive`: the figures of the drive (lap time,
  /// cross-track error) for either, computed when the scenario is loaded (commands left out).
  enum class Driver { Waypoints, PurePursuit };
  Driver driver = Driver::Waypoints;
  PurePursuitOptions pursuit;
  CourseDrive drive;
};

struct Scenario {
  std::string name;          ///< from the file name unless given
  std::string description;
  CameraConfig camera;
  WorldConfig world;
  SensorConfig sensor;           ///< the camera (`sensor:`, or the camera of `sensors:`)
  std::vector<ImuConfig> imus;   ///< the IMUs of `sensors:` (none by default)
  EstimatorConfig estimator;
  std::optional<PlanarConfig> planar;  ///< a planar robot scenario (`robot:`); camera and world unused
  double duration = 10.0;    ///< [s]
  std::uint64_t seed = 1;
  std::string source_path;   ///< file it was loaded from
  std::string canonical;     ///< canonical YAML text of the scenario (hashed into outputs)

  /// Number of camera frames: floor(duration * frame_rate) + 1 (frame 0 at t = 0). A planar
  /// robot's: its scans within the duration (planarFrameCount).
  int frameCount() const;
};

/// The scans of a planar scenario within `duration`: Huang's circles floor(duration / dt) + 1;
/// Bailey's loop the scans of the loop (every observe_every control steps, the first at t = 0)
/// up to the duration.
int planarFrameCount(const PlanarConfig& planar, double duration, std::uint64_t seed);

}  // namespace sim
