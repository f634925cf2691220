#include "sim/world.hpp"

#include <box2d/box2d.h>

#include <cassert>
#include <cmath>

#include "sim/physics_bodies.hpp"
#include "slam/geometry/so3.hpp"

namespace sim {

namespace {

slam::SE3 planarPose(const Eigen::Vector2d& p, double yaw) {
  slam::SE3 T;
  T.R = slam::rotZ(yaw);
  T.t = Eigen::Vector3d(p.x(), p.y(), 0.0);
  return T;
}

render::Solid footprintSolid(const Footprint& fp, const Eigen::Vector2d& p, double yaw, int object) {
  render::Solid s;
  s.T_ws = planarPose(p, yaw);
  s.object = object;
  if (fp.shape == Footprint::Shape::Box) {
    s.shape = render::Solid::Shape::Box;
    s.size = Eigen::Vector3d(fp.size.x(), fp.size.y(), fp.height);
  } else {
    s.shape = render::Solid::Shape::Cylinder;
    s.size = Eigen::Vector3d(fp.radius, fp.radius, fp.height);
  }
  return s;
}

}  // namespace

slam::SE3 ObjectState::pose() const { return planarPose(p_w, yaw); }

Eigen::Vector3d sampleLateralSurface(const Footprint& fp, slam::Rng& rng) {
  const double z = rng.uniform(0.0, fp.height);
  if (fp.shape == Footprint::Shape::Circle) {
    const double a = rng.uniform(0.0, 2.0 * M_PI);
    return Eigen::Vector3d(fp.radius * std::cos(a), fp.radius * std::sin(a), z);
  }
  // Walk the rectangle's perimeter counter-clockwise from (+hx, -hy).
  const double hx = 0.5 * fp.size.x(), hy = 0.5 * fp.size.y();
  double s = rng.uniform(0.0, 2.0 * (fp.size.x() + fp.size.y()));
  if (s < fp.size.y()) return Eigen::Vector3d(hx, -hy + s, z);
  s -= fp.size.y();
  if (s < fp.size.x()) return Eigen::Vector3d(hx - s, hy, z);
  s -= fp.size.x();
  if (s < fp.size.y()) return Eigen::Vector3d(-hx, hy - s, z);
  s -= fp.size.y();
  return Eigen::Vector3d(-hx + s, -hy, z);
}

struct World::Physics {
  b2World world{b2Vec2(0.0f, 0.0f)};  // top view: no gravity in the ground plane
  std::unique_ptr<MovingObjects> objects;
  double dt = 0.0;
};

World::World(const Scenario& scenario, std::uint64_t run) : scenario_(scenario), physics_(new Physics) {
  const WorldConfig& wc = scenario.world;
  Physics& ph = *physics_;
  ph.dt = 1.0 / (scenario.camera.frame_rate * wc.physics.substeps);

  // Walls and obstacles: static Box2D bodies and solids for occlusion.
  for (const WallConfig& w : wc.walls) {
    Eigen::Vector2d mid;
    double yaw = 0.0;
    addStaticWall(ph.world, w, &mid, &yaw);
    Footprint fp;
    fp.shape = Footprint::Shape::Box;
    fp.size = Eigen::Vector2d((w.to - w.from).norm(), w.thickness);
    fp.height = w.height;
    static_solids_.push_back(footprintSolid(fp, mid, yaw, -1));
  }
  for (const ObstacleConfig& o : wc.obstacles) {
    addStaticFootprint(ph.world, o.position, o.yaw, o.footprint);
    static_solids_.push_back(footprintSolid(o.footprint, o.position, o.yaw, -1));
  }
  // Moving objects: dynamic bodies commanded by their behaviours (sim/physics_bodies.hpp).
  ph.objects = std::make_unique<MovingObjects>(ph.world, wc.objects, scenario.seed, run);

  const std::uint64_t map_run = wc.fixed_map ? 0 : run;
  // Known-target points first (ids 0 .. n-1), then the point sets, one random stream each.
  int next_id = 0;
  for (const Eigen::Vector3d& p : wc.target.points) static_points_.push_back({next_id++, p});
  for (std::size_t k = 0; k < wc.points.size(); ++k) {
    const PointSetConfig& ps = wc.points[k];
    slam::Rng rng(scenario.seed, map_run, "map/points/" + std::to_string(k));
    auto add = [&](const Eigen::Vector3d& p) { static_points_.push_back({next_id++, p}); };
    switch (ps.where) {
      case PointSetConfig::Where::Explicit:
        for (const auto& p : ps.points) add(p);
        break;
      case PointSetConfig::Where::Walls: {
        // Uniform over the area of both faces of every wall.
        std::vector<double> area;
        double total = 0.0;
        for (const WallConfig& w : wc.walls) total += (w.to - w.from).norm() * w.height, area.push_back(total);
        for (int n = 0; n < ps.count; ++n) {
          const double r = rng.uniform(0.0, total);
          std::size_t wi = 0;
          while (wi + 1 < area.size() && r >= area[wi]) ++wi;
          const WallConfig& w = wc.walls[wi];
          const Eigen::Vector2d d = (w.to - w.from).normalized();
          const Eigen::Vector2d nrm(-d.y(), d.x());
          const double s = rng.uniform(0.0, (w.to - w.from).norm());
          const double z = rng.uniform(0.0, w.height);
          const double side = rng.uniform() < 0.5 ? -1.0 : 1.0;
          const Eigen::Vector2d xy = w.from + s * d + side * 0.5 * w.thickness * nrm;
          add(Eigen::Vector3d(xy.x(), xy.y(), z));
        }
        break;
      }
      case PointSetConfig::Where::Obstacles: {
        std::vector<double> area;
        double total = 0.0;
        for (const ObstacleConfig& o : wc.obstacles) {
          const Footprint& f = o.footprint;
          const double perimeter =
              f.shape == Footprint::Shape::Box ? 2.0 * (f.size.x() + f.size.y()) : 2.0 * M_PI * f.radius;
          total += perimeter * f.height;
          area.push_back(total);
        }
        for (int n = 0; n < ps.count; ++n) {
          const double r = rng.uniform(0.0, total);
          std::size_t oi = 0;
          while (oi + 1 < area.size() && r >= area[oi]) ++oi;
          const ObstacleConfig& o = wc.obstacles[oi];
          add(planarPose(o.position, o.yaw).R * sampleLateralSurface(o.footprint, rng) +
              Eigen::Vector3d(o.position.x(), o.position.y(), 0.0));
        }
        break;
      }
      case PointSetConfig::Where::Ground:
        for (int n = 0; n < ps.count; ++n)
          add(Eigen::Vector3d(rng.uniform(ps.min.x(), ps.max.x()), rng.uniform(ps.min.y(), ps.max.y()), 0.0));
        break;
      case PointSetConfig::Where::Volume:
        for (int n = 0; n < ps.count; ++n)
          add(Eigen::Vector3d(rng.uniform(ps.min.x(), ps.max.x()), rng.uniform(ps.min.y(), ps.max.y()),
                              rng.uniform(ps.min.z(), ps.max.z())));
        break;
    }
  }
  // Object features get the ids after the static points, object by object.
  for (std::size_t i = 0; i < wc.objects.size(); ++i) {
    const ObjectConfig& oc = wc.objects[i];
    slam::Rng rng(scenario.seed, map_run, "map/object/" + oc.name);
    for (int n = 0; n < oc.feature_count; ++n)
      object_features_.push_back({next_id++, static_cast<int>(i), sampleLateralSurface(oc.footprint, rng)});
  }

  objects_.resize(wc.objects.size());
  readStates(true);
}

World::~World() = default;

double World::time() const { return frame_ / scenario_.camera.frame_rate; }

void World::advanceFrame() {
  Physics& ph = *physics_;
  const PhysicsConfig& pc = scenario_.world.physics;
  for (int step = 0; step < pc.substeps; ++step) {
    ph.objects->command(time() + step * ph.dt, ph.dt);
    ph.world.Step(static_cast<float>(ph.dt), pc.velocity_iterations, pc.position_iterations);
  }
  ++frame_;
  readStates(false);
}

void World::readStates(bool first) {
  const double fps = scenario_.camera.frame_rate;
  const MovingObjects& mo = *physics_->objects;
  for (std::size_t i = 0; i < mo.size(); ++i) {
    ObjectState& s = objects_[i];
    const Eigen::Vector2d v_prev = s.v_w;
    const double w_prev = s.yaw_rate;
    s.p_w = mo.position(i);
    s.yaw = mo.yaw(i);
    s.v_w = mo.velocity(i);
    s.yaw_rate = mo.yawRate(i);
    if (first) {
      s.a_w.setZero();
      s.yaw_acc = 0.0;
    } else {
      s.a_w = (s.v_w - v_prev) * fps;
      s.yaw_acc = (s.yaw_rate - w_prev) * fps;
    }
  }
}

Eigen::Vector3d World::featurePosition(const ObjectFeature& f) const {
  const slam::SE3 T = objects_[f.object].pose();
  return T.R * f.p_o + T.t;
}

render::Scene World::scene(const slam::Pinhole& camera, const slam::SE3& T_wc) const {
  render::Scene sc;
  sc.frame = frame_;
  sc.t = time();
  sc.camera = camera;
  sc.T_wc = T_wc;
  sc.points.reserve(static_points_.size() + object_features_.size());
  for (const StaticPoint& p : static_points_) sc.points.push_back({p.id, p.p_w, -1});
  for (const ObjectFeature& f : object_features_) sc.points.push_back({f.id, featurePosition(f), f.object});
  sc.solids = static_solids_;
  for (std::size_t i = 0; i < objects_.size(); ++i)
    sc.solids.push_back(footprintSolid(scenario_.world.objects[i].footprint, objects_[i].p_w, objects_[i].yaw,
                                       static_cast<int>(i)));
  return sc;
}

}  // namespace sim
