#include "sim/planar/planar_run.hpp"

#include <cassert>
#include <cmath>

#include <memory>

#include "sim/planar/range_bearing_sensor.hpp"
#include "sim/planar/robot_body.hpp"
#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/huang_circle.hpp"

namespace sim {

namespace {

slam::RangeBearingScan scanOf(const std::vector<slam::RangeBearingObservation>& obs, int index, double t,
                              double sigma_range, double sigma_bearing) {
  slam::RangeBearingScan s;
  s.index = index;
  s.t = t;
  for (const slam::RangeBearingObservation& o : obs)
    s.returns.push_back(slam::RangeBearing{o.landmark, o.z(0), o.z(1), sigma_range, sigma_bearing});
  return s;
}

// The Box2D body of `truth: box2d`, or null; with the sensor model, the landmarks as its poles.
std::unique_ptr<PlanarRobotBody> makeBody(const PlanarConfig& pc, const slam::Vec3& start,
                                          const std::vector<slam::Vec2>& landmarks, std::uint64_t seed,
                                          std::uint64_t run) {
  if (!pc.box2d) return nullptr;
  PlanarRobotBodyOptions o;
  o.radius = pc.radius;
  o.substeps = pc.substeps;
  o.objects_collide = pc.objects_collide;
  auto body = std::make_unique<PlanarRobotBody>(start, pc.walls, pc.obstacles, o, pc.objects, seed, run);
  if (pc.sensor) body->addPoles(landmarks, pc.sensor->pole_radius);
  return body;
}

// The sensor model's scan (robot.sensor), as the generator's observations type.
class SensorModel {
 public:
  SensorModel(const PlanarConfig& pc, std::uint64_t seed, std::uint64_t run)
      : noise_(seed, run, "planar/rb_noise"), dropout_(seed, run, "planar/rb_dropout"), clutter_(seed, run, "planar/rb_clutter") {
    const PlanarConfig::Sensor& s = *pc.sensor;
    o_.min_range = s.min_range, o_.max_range = s.max_range, o_.fov = s.fov;
    o_.sigma_range = s.sigma_range, o_.sigma_bearing = s.sigma_bearing;
    o_.dropout = s.dropout, o_.clutter = s.clutter, o_.occlusion = s.occlusion;
  }
  std::vector<slam::RangeBearing> scan(const slam::Vec3& x, const std::vector<slam::Vec2>& landmarks,
                                       const PlanarRobotBody* body) {
    return measureRangeBearing(x, landmarks, body, o_, {&noise_, &dropout_, &clutter_});
  }

 private:
  RangeBearingSensorOptions o_;
  slam::Rng noise_, dropout_, clutter_;
};

}  // namespace

PlanarRun::PlanarRun(const Scenario& scenario, std::uint64_t run) {
  assert(scenario.planar);
  const PlanarConfig& pc = *scenario.planar;
  const int frames = planarFrameCount(pc, scenario.duration, scenario.seed);
  frames_.resize(static_cast<std::size_t>(frames));
  if (pc.course == PlanarConfig::Course::HuangCircle) {
    // One control step per scan: the velocities measured over [t_k, t_k+1) are the sample at t_k.
    slam::HuangCircleConfig c = pc.huang;
    c.steps = frames - 1;
    control_dt_ = c.dt;
    slam::HuangCircleRun sim(c, scenario.seed, run);
    landmarks_ = sim.landmarks();
    std::unique_ptr<PlanarRobotBody> body = makeBody(pc, sim.truePose(), landmarks_, scenario.seed, run);
    const auto keepObjects = [&] {
      if (body && !pc.objects.empty()) object_states_.push_back(body->objectStates());
    };
    keepObjects();
    std::unique_ptr<SensorModel> sensor = pc.sensor ? std::make_unique<SensorModel>(pc, scenario.seed, run) : nullptr;
    std::vector<std::vector<slam::RangeBearing>> model_scans;
    if (sensor) model_scans.push_back(sensor->scan(sim.truePose(), landmarks_, body.get()));
    poses_.push_back(sim.truePose());
    std::vector<std::vector<slam::RangeBearingObservation>> obs;
    obs.push_back(sim.observe());
    std::vector<slam::Vec2> controls;
    for (int k = 1; k < frames; ++k) {
      sim.advance();
      if (body) {
        body->driveUnicycle(c.v, c.w, c.dt);  // the commanded velocities (the truth's)
        sim.setTruePose(body->pose());
      }
      controls.push_back(sim.lastControl());
      poses_.push_back(sim.truePose());
      obs.push_back(sim.observe());
      if (sensor) model_scans.push_back(sensor->scan(sim.truePose(), landmarks_, body.get()));
      keepObjects();
    }
    if (body) collision_steps_ = body->collisionSteps(), object_collision_steps_ = body->objectCollisionSteps();
    for (int k = 0; k < frames; ++k) {
      FrameData& f = frames_[static_cast<std::size_t>(k)];
      f.t = k * c.dt;
      f.step = k;
      if (k < frames - 1) {
        slam::BodyVelocity bv;
        bv.t = f.t;
        bv.v_b = Eigen::Vector3d(controls[k](0), 0.0, 0.0);
        bv.w_b = Eigen::Vector3d(0.0, 0.0, controls[k](1));
        f.events.push_back(slam::SensorEvent{f.t, pc.odometry_id, bv});
      }
      slam::RangeBearingScan scan = scanOf(obs[static_cast<std::size_t>(k)], k, f.t, c.sigma_range, c.sigma_bearing);
      if (sensor) scan.returns = model_scans[static_cast<std::size_t>(k)];
      f.events.push_back(slam::SensorEvent{f.t, pc.range_bearing_id, scan});
    }
  } else {
    // A control step every dt, a scan every observe_every steps; the noisy controls of step s
    // (held over [t_s, t_s+1)) are the sample at t_s.
    const slam::BaileyLoopConfig& c = pc.bailey;
    control_dt_ = c.dt;
    slam::BaileyLoopRun sim(c, scenario.seed, run);
    landmarks_ = sim.landmarks();
    std::unique_ptr<PlanarRobotBody> body = makeBody(pc, sim.truePose(), landmarks_, scenario.seed, run);
    const auto keepObjects = [&] {
      if (body && !pc.objects.empty()) object_states_.push_back(body->objectStates());
    };
    keepObjects();
    std::unique_ptr<SensorModel> sensor = pc.sensor ? std::make_unique<SensorModel>(pc, scenario.seed, run) : nullptr;
    std::vector<std::vector<slam::RangeBearing>> model_scans;
    if (sensor) model_scans.push_back(sensor->scan(sim.truePose(), landmarks_, body.get()));
    const int S = std::min(sim.steps(), (frames - 1) * c.observe_every);
    poses_.push_back(sim.truePose());
    std::vector<slam::Vec2> controls;
    std::vector<std::vector<slam::RangeBearingObservation>> obs;
    obs.push_back(sim.observe());
    for (int s = 1; s <= S; ++s) {
      const slam::Vec2 u = sim.command(s - 1);
      sim.advance();
      if (body) {
        // The waypoint steering's commands are those of the collision-free path (open loop).
        body->driveBicycle(u(0), u(1), c.wheelbase, c.dt);
        sim.setTruePose(body->pose());
      }
      controls.push_back(sim.lastControl());
      poses_.push_back(sim.truePose());
      if (sim.observationDue()) {
        obs.push_back(sim.observe());
        if (sensor) model_scans.push_back(sensor->scan(sim.truePose(), landmarks_, body.get()));
        keepObjects();
      }
    }
    if (body) collision_steps_ = body->collisionSteps(), object_collision_steps_ = body->objectCollisionSteps();
    for (int k = 0; k < frames; ++k) {
      FrameData& f = frames_[static_cast<std::size_t>(k)];
      f.step = k * c.observe_every;
      f.t = f.step * c.dt;
      const int first = k == 0 ? 0 : (k - 1) * c.observe_every + 1;
      for (int s = first; s <= f.step && s < S; ++s) {
        slam::SpeedSteer u;
        u.t = s * c.dt;
        u.speed = controls[static_cast<std::size_t>(s)](0);
        u.steer = controls[static_cast<std::size_t>(s)](1);
        f.events.push_back(slam::SensorEvent{u.t, pc.odometry_id, u});
      }
      slam::RangeBearingScan scan = scanOf(obs[static_cast<std::size_t>(k)], k, f.t, c.sigma_range, c.sigma_bearing);
      if (sensor) scan.returns = model_scans[static_cast<std::size_t>(k)];
      f.events.push_back(slam::SensorEvent{f.t, pc.range_bearing_id, scan});
    }
  }
  ids_.statics = static_cast<int>(landmarks_.size());
}

const std::vector<slam::SensorEvent>& PlanarRun::next() {
  assert(!done());
  const FrameData& f = frames_[static_cast<std::size_t>(next_)];
  ++next_;
  const slam::Vec3& x = poses_[static_cast<std::size_t>(f.step)];
  camera_ = CameraState{};
  camera_.t = f.t;
  camera_.T_wc.R = Eigen::AngleAxisd(x(2), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  camera_.T_wc.t = Eigen::Vector3d(x(0), x(1), 0.0);
  return f.events;
}

bool PlanarRun::feature(int id, Eigen::Matrix<double, 6, 1>* y, int* object) const {
  *object = -1;
  if (id < 0 || id >= static_cast<int>(landmarks_.size())) return false;
  const slam::Vec2& l = landmarks_[static_cast<std::size_t>(id)];
  *y << l.x(), l.y(), 0.0, 0.0, 0.0, 0.0;
  return true;
}

Eigen::Vector3d PlanarRun::staticPoint(int i) const {
  const slam::Vec2& l = landmarks_[static_cast<std::size_t>(i)];
  return Eigen::Vector3d(l.x(), l.y(), 0.0);
}

bool PlanarRun::truePoseAt(double t, slam::Vec3* pose) const {
  const double s = std::round(t / control_dt_);
  if (!(s >= 0.0 && s < static_cast<double>(poses_.size())) || std::abs(t - s * control_dt_) > 1e-6 * control_dt_)
    return false;
  *pose = poses_[static_cast<std::size_t>(s)];
  return true;
}

}  // namespace sim
