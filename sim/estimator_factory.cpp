#include "sim/estimator_factory.hpp"

#include <stdexcept>

#include "sim/planar/planar_run.hpp"
#include "sim/scoring/classification.hpp"
#include "slam/bot/known_camera_trackers.hpp"
#include "slam/deadreckoning/dead_reckoning.hpp"
#include "slam/localmaps/local_maps_estimator.hpp"
#include "slam/monoslambot/monoslambot_estimator.hpp"
#include "slam/planar/planar_estimator.hpp"
#include "slam/vislam/vislam_ekf.hpp"
#include "slam/util/rng.hpp"

namespace sim {

namespace {

Eigen::Vector3d normal3(slam::Rng& rng) { return Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()); }

// The filter's prior, drawn around the truth so that the truth is a sample of it.
slam::MonoSlam::InitialCamera initialCamera(const EstimatorConfig& e, const CameraState& truth, slam::Rng& rng) {
  slam::MonoSlam::InitialCamera ic;
  ic.t0 = truth.t;
  ic.sigma_position = e.init_sigma_position;
  ic.sigma_orientation = e.init_sigma_orientation;
  ic.sigma_velocity = e.init_sigma_velocity;
  ic.sigma_angular_velocity = e.init_sigma_angular_velocity;
  // Truth = estimate (+) delta with delta ~ N(0, P0): estimate = truth (+) (-delta) to first order.
  slam::Vec6 d;
  d.head<3>() = e.init_sigma_position * normal3(rng);
  d.tail<3>() = e.init_sigma_orientation * normal3(rng);
  ic.T_wc = slam::posePlus(truth.T_wc, -d);
  ic.v_w = truth.v_w + e.init_sigma_velocity * normal3(rng);
  ic.omega_c = truth.omega_c + e.init_sigma_angular_velocity * normal3(rng);
  return ic;
}

// The known target's points, each drawn around the truth with the target's sd (stream
// "filter_init", after the camera prior).
template <class E>
void addKnownTarget(E& estimator, const Scenario& s, const TruthSource& truth, slam::Rng& rng) {
  const double ts = s.world.target.sigma;
  for (int i = 0; i < truth.ids().targets; ++i) {
    const Eigen::Vector3d p = truth.staticPoint(i) + ts * normal3(rng);
    estimator.addKnownLandmark(i, p, Eigen::Matrix3d::Identity() * ts * ts);
  }
}

// Prior means of new trackers drawn around the truth (w along the optical axis, v in the
// camera frame), so that the truth is a sample of the tracker's prior (`truth_sampled`).
slam::TrackerBank::PriorMeans truthSampledPriors(const TruthSource& truth, const Scenario& s, std::uint64_t run) {
  const slam::BotOptions b = s.estimator.trackers.bank.bot;  // not type-dependent
  auto rng = std::make_shared<slam::Rng>(s.seed, run, "tracker_init");
  return [&truth, rng, b](int id, const slam::SE3& T_wc, double* w, Eigen::Vector3d* v) {
    slam::Vec6 y;
    int object = -1;
    if (!truth.feature(id, &y, &object)) return false;
    const Eigen::Vector3d p_c = T_wc.R.transpose() * (y.head<3>() - T_wc.t);
    if (!(p_c.z() > 0.0)) return false;
    *w = 1.0 / p_c.z() + b.inverse_depth_sigma * rng->normal();
    *v = T_wc.R.transpose() * y.tail<3>() + b.sigma_velocity * normal3(*rng);
    return true;
  };
}

// The planar robot's filters (docs/planar-slam.md, section 15): the odometry and sensor noise
// of the scenario's course; the start pose is the true one with zero covariance (it defines
// the world frame, as in the planar Monte Carlo harness).
EstimatorSetup makePlanarEstimator(const Scenario& scenario, const EstimatorConfig& est, const TruthSource& truth,
                                   std::uint64_t run) {
  using Type = EstimatorConfig::Type;
  if (!scenario.planar)
    throw std::invalid_argument(std::string("estimator type '") + estimatorTypeName(est.type) +
                                "' is a planar robot's filter: the scenario needs a robot: section");
  const PlanarConfig& pc = *scenario.planar;
  slam::PlanarEstimatorOptions o;
  switch (est.type) {
    case Type::RobocentricEkf: o.filter = slam::PlanarEstimatorOptions::Filter::Robocentric; break;
    case Type::FastSlam: o.filter = slam::PlanarEstimatorOptions::Filter::FastSlam; break;
    case Type::IdealEkf: o.linearisation = slam::Linearisation::Ideal; break;
    case Type::FejEkf: o.linearisation = slam::Linearisation::FirstEstimates; break;
    case Type::OcEkf: o.linearisation = slam::Linearisation::ObservabilityConstrained; break;
    default: o.linearisation = slam::Linearisation::Standard; break;
  }
  if (pc.course == PlanarConfig::Course::HuangCircle) {
    const slam::HuangCircleConfig& c = pc.huang;
    o.vehicle = slam::PlanarEstimatorOptions::Vehicle::Unicycle;
    o.sigma_speed = c.sigma_v_fraction * c.v;
    o.sigma_turn_rate = c.sigma_w;
    o.sigma_range = c.sigma_range;
    o.sigma_bearing = c.sigma_bearing;
  } else {
    const slam::BaileyLoopConfig& c = pc.bailey;
    o.vehicle = slam::PlanarEstimatorOptions::Vehicle::Bicycle;
    o.wheelbase = c.wheelbase;
    o.sigma_speed = c.sigma_v;
    o.sigma_steer = c.sigma_steer;
    o.unbiased_increment = c.unbiased_increment;
    o.sigma_range = c.sigma_range;
    o.sigma_bearing = c.sigma_bearing;
  }
  if (pc.sensor) {  // the sensor model's noise (robot.sensor)
    o.sigma_range = pc.sensor->sigma_range;
    o.sigma_bearing = pc.sensor->sigma_bearing;
  }
  o.fastslam = est.fastslam;
  o.observability_from = est.observability_from;
  o.association = est.association;
  const auto* source = dynamic_cast<const PlanarRun*>(&truth);
  if (!source) throw std::invalid_argument("the planar filters run on the planar robot's simulation only");
  slam::Vec3 start;
  source->truePoseAt(0.0, &start);
  o.initial_pose = start;
  EstimatorSetup setup;
  setup.truth_hooks = {"initial_state"};
  slam::PlanarTruthHook hook;
  if (est.type == Type::IdealEkf) {
    hook.pose = [source](double t, slam::Vec3* pose) { return source->truePoseAt(t, pose); };
    hook.landmarks = &source->landmarks();
    setup.truth_hooks.push_back("ideal_linearisation");
  }
  auto filter = std::make_unique<slam::PlanarSlamEstimator>(o, slam::Rng(scenario.seed, run, "planar/fastslam"),
                                                            std::move(hook));
  if (o.association.method != slam::AssociationMethod::Known) {
    const slam::PlanarSlamEstimator* f = filter.get();  // owned by setup.estimator
    setup.association = [f] { return f->associationCounts(); };
  }
  setup.estimator = std::move(filter);
  setup.estimates_camera = true;
  setup.gauge = "true start pose with zero covariance: the world frame is the robot's first pose, absolute NEES "
                "meaningful";
  return setup;
}

}  // namespace

EstimatorConfig resolveEstimatorConfig(const EstimatorConfig& config) {
  using Type = EstimatorConfig::Type;
  EstimatorConfig e = config;
  if (!e.trackers.enabled) e.trackers.enabled = e.type == Type::Bot || e.type == Type::MonoSlamBot || e.type == Type::Oracle;
  if (!e.trackers.ego_motion)
    e.trackers.ego_motion =
        e.type == Type::Bot ? TrackerConfig::EgoMotion::KnownCamera : TrackerConfig::EgoMotion::SlamCamera;
  if (!e.consistency_window && e.type == Type::MonoSlamBot) e.consistency_window = 8;
  if (e.consistency_window) e.monoslam.consistency_window = *e.consistency_window;
  return e;
}

EstimatorSetup makeEstimator(const Scenario& scenario, const TruthSource& truth, std::uint64_t run) {
  const EstimatorConfig est = resolveEstimatorConfig(scenario.estimator);
  using Type = EstimatorConfig::Type;
  const bool known_camera = *est.trackers.ego_motion == TrackerConfig::EgoMotion::KnownCamera;
  const bool truth_priors = *est.trackers.enabled && est.trackers.init == TrackerConfig::Init::TruthSampled;
  const bool image = scenario.sensor.type == SensorConfig::Type::Image;
  EstimatorSetup setup;

  if (isPlanarEstimator(est.type)) return makePlanarEstimator(scenario, est, truth, run);
  if (scenario.planar)
    throw std::invalid_argument(std::string("estimator type '") + estimatorTypeName(est.type) +
                                "' needs a camera; a planar robot scenario takes ekf_slam, ideal_ekf, fej_ekf, oc_ekf, "
                                "robocentric_ekf or fastslam");
  switch (est.type) {
    case Type::Bot: {
      if (image) throw std::invalid_argument("sensor type 'image' needs an estimator with SLAM, not 'bot'");
      // The features on moving objects, by the truth labels.
      auto labels = [&truth](int id) { return truth.ids().kind(id) == FeatureIdLayout::Kind::ObjectFeature; };
      auto bot = std::make_unique<slam::KnownCameraTrackers>(scenario.camera.intrinsics, est.trackers.bank, labels,
                                                             est.monoslam.health);
      if (truth_priors) bot->bank().setPriorMeans(truthSampledPriors(truth, scenario, run));
      setup.estimator = std::move(bot);
      setup.known_pose = true;
      setup.truth_hooks = {"labels"};
      if (truth_priors) setup.truth_hooks.push_back("tracker_priors");
      setup.truth_hooks.push_back("known_camera");
      return setup;
    }
    case Type::DeadReckoning: {
      if (image) throw std::invalid_argument("estimator type 'dead_reckoning' uses no image: use the projection sensor");
      slam::DeadReckoningOptions o;
      o.filter = est.monoslam;
      o.target_frames = est.dead_reckoning_target_frames;
      slam::Rng init_rng(scenario.seed, run, "filter_init");
      auto dr = std::make_unique<slam::DeadReckoningCamera>(scenario.camera.intrinsics, o,
                                                            initialCamera(est, truth.camera(), init_rng));
      addKnownTarget(*dr, scenario, truth, init_rng);
      setup.estimator = std::move(dr);
      setup.estimates_camera = true;
      setup.truth_hooks = {"initial_state"};
      return setup;
    }
    case Type::Vislam: {
      // The stereo pair and the first IMU with velocity output (docs/vislam.md).
      if (image || !scenario.sensor.stereo)
        throw std::invalid_argument(
            "estimator type 'vislam' needs the stereo pair of the projection sensor (sensor.stereo: {baseline: ...})");
      const ImuConfig* imu = nullptr;
      for (const ImuConfig& c : scenario.imus)
        if (c.output == ImuConfig::Output::Velocity) {
          imu = &c;
          break;
        }
      if (!imu)
        throw std::invalid_argument(
            "estimator type 'vislam' needs an IMU with 'output: velocity' in sensors: (it predicts with body velocities)");
      slam::StereoRig rig;
      const slam::Pinhole& K = scenario.camera.intrinsics;
      rig.fx = K.fx, rig.fy = K.fy, rig.cx = K.cx, rig.cy = K.cy, rig.width = K.width, rig.height = K.height;
      rig.b = scenario.sensor.stereo->baseline;
      slam::SE3 T_ci;  // IMU to camera: p_c = R_ci p_i + t_ci
      T_ci.R = imu->R_ci;
      T_ci.t = imu->t_ci;
      rig.T_imu_cam = slam::inverse(T_ci);
      slam::VislamOptions o = est.vislam;
      if (!est.vislam_W_given) {
        slam::Vec6 d;
        d << slam::Vec3::Constant(imu->velocity_noise_density * imu->velocity_noise_density),
            slam::Vec3::Constant(imu->gyro_noise_density * imu->gyro_noise_density);
        o.W = d.asDiagonal();
      }
      o.health = est.monoslam.health;
      // The prior of the IMU pose, drawn around the truth in the filter's perturbation
      // (T = T_hat exp(xi^)), so that the truth is a sample of it.
      slam::Rng init_rng(scenario.seed, run, "filter_init");
      slam::VislamEkf::InitialPose ip;
      ip.t0 = truth.camera().t;
      slam::Vec6 sd;
      sd << slam::Vec3::Constant(est.init_sigma_position), slam::Vec3::Constant(est.init_sigma_orientation);
      slam::Vec6 delta;
      for (int i = 0; i < 6; ++i) delta(i) = sd(i) * init_rng.normal();
      const slam::SE3 T_wi = slam::compose(truth.camera().T_wc, T_ci);
      ip.T_wi = slam::compose(T_wi, slam::se3Exp(-delta));
      ip.P = sd.cwiseAbs2().asDiagonal();
      auto filter = std::make_unique<slam::VislamEkf>(rig, o, ip);
      setup.truth_hooks = {"initial_state"};
      if (o.mode == slam::VislamMode::Localize) {
        // The known map: every static point, exact.
        for (int i = 0; i < truth.ids().statics; ++i) filter->addKnownLandmark(i, truth.staticPoint(i));
        setup.truth_hooks.push_back("known_map");
      }
      if (o.mode == slam::VislamMode::Map) {
        setup.known_pose = true;
        setup.truth_hooks.push_back("known_camera");
      }
      setup.estimates_camera = o.mode != slam::VislamMode::Map;
      setup.gauge = "initial pose prior drawn around the truth, metric stereo: frame and scale fixed, absolute NEES "
                    "meaningful";
      setup.estimator = std::move(filter);
      return setup;
    }
    case Type::MonoSlam:
    case Type::MonoSlamBot:
    case Type::Oracle: {
      if (est.type == Type::MonoSlam && est.local_maps) {
        // MonoSLAM in bounded local maps (docs/localmaps.md); map 0 holds the known target.
        slam::LocalMapsOptions lo = *est.local_maps;
        lo.filter = est.monoslam;
        lo.filter.ransac_seed = slam::Rng(scenario.seed, run, "filter_ransac").next();  // 1-point RANSAC's hypotheses
        slam::Rng init_rng(scenario.seed, run, "filter_init");
        auto filter = std::make_unique<slam::LocalMapsEstimator>(scenario.camera.intrinsics, lo,
                                                                 initialCamera(est, truth.camera(), init_rng));
        addKnownTarget(*filter, scenario, truth, init_rng);
        setup.truth_hooks = {"initial_state"};
        setup.estimates_camera = true;
        setup.local_maps = filter.get();  // owned by setup.estimator (or by the image stage in front of it)
        setup.estimator = std::move(filter);
        break;
      }
      const bool classify = est.type == Type::MonoSlamBot;
      const bool trackers_on = *est.trackers.enabled;
      slam::MonoSlamBotEstimatorOptions eo;
      eo.name = estimatorTypeName(est.type);
      eo.trackers = trackers_on;
      eo.classify = classify;
      slam::MonoSlamBotOptions& mo = eo.filter;
      mo = est.monoslambot;
      mo.slam = est.monoslam;
      mo.slam.ransac_seed = slam::Rng(scenario.seed, run, "filter_ransac").next();  // 1-point RANSAC's hypotheses
      mo.trackers = est.trackers.bank;
      // Rays as correlated need the SLAM camera's pose clones (with a known camera there is
      // no pose covariance to correlate).
      mo.correlated_rays = classify && !known_camera && est.monoslambot.correlated_rays;
      slam::Rng init_rng(scenario.seed, run, "filter_init");
      auto filter = std::make_unique<slam::MonoSlamBotEstimator>(scenario.camera.intrinsics, eo,
                                                                 initialCamera(est, truth.camera(), init_rng));
      addKnownTarget(*filter, scenario, truth, init_rng);
      setup.truth_hooks = {"initial_state"};
      if (!classify) {
        // Without the classifier the routing is by labels: the truth's (moving now) when
        // moving features are tracked, every feature static otherwise (plain MonoSLAM).
        if (trackers_on) {
          filter->filter().setOracle([&truth](int id) {
            int object = -1;
            return truth.speed(id, &object) > kMovingSpeed;
          });
          setup.truth_hooks.push_back("labels");
        } else {
          filter->filter().setOracle([](int) { return false; });
        }
      }
      if (truth_priors) {
        filter->filter().trackers().setPriorMeans(truthSampledPriors(truth, scenario, run));
        setup.truth_hooks.push_back("tracker_priors");
      }
      if (known_camera && (trackers_on || classify)) {
        setup.known_pose = true;
        setup.truth_hooks.push_back("known_camera");
      }
      setup.estimates_camera = true;
      setup.estimator = std::move(filter);
      break;
    }
    default:
      throw std::logic_error("makeEstimator: a planar type past the planar branch");
  }

  if (image) {
    slam::FrontEndOptions fo = scenario.sensor.frontend;
    fo.pixel_sigma_px = scenario.sensor.pixel_sigma;
    fo.default_search_radius_px = scenario.sensor.search_radius;
    slam::ActiveSearchOptions ao;
    ao.search_radius_px = scenario.sensor.search_radius;
    if (scenario.sensor.movingMaskOn()) {
      ao.mask = scenario.sensor.moving_mask;
      ao.mask_gates = scenario.sensor.moving_cue != SensorConfig::MovingCue::Geometric;
      ao.mask_frames = scenario.sensor.mask_frames;
      if (scenario.sensor.mask_true_camera) setup.truth_hooks.push_back("mask_true_camera");
      if (ao.mask->compensation == slam::detection::Compensation::kDepth)
        setup.truth_hooks.push_back("mask_rendered_depth");
    }
    auto stage = std::make_unique<slam::ActiveSearchEstimator>(scenario.camera.intrinsics, fo, ao,
                                                               std::move(setup.estimator));
    setup.image_stage = stage.get();
    setup.estimator = std::move(stage);
  }
  return setup;
}

}  // namespace sim
