#include "sim/world.hpp"

#include <box2d/b2_distance.h>
#include <box2d/box2d.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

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

// Box2D fixture for a footprint (Box2D copies the shape, so locals suffice).
void attachFootprint(b2Body* body, const Footprint& fp, double density, double restitution) {
  b2FixtureDef fd;
  b2PolygonShape box;
  b2CircleShape circle;
  if (fp.shape == Footprint::Shape::Box) {
    box.SetAsBox(static_cast<float>(0.5 * fp.size.x()), static_cast<float>(0.5 * fp.size.y()));
    fd.shape = &box;
  } else {
    circle.m_radius = static_cast<float>(fp.radius);
    fd.shape = &circle;
  }
  fd.density = static_cast<float>(density);
  fd.friction = 0.0f;
  fd.restitution = static_cast<float>(restitution);
  fd.restitutionThreshold = restitution > 0.0 ? 0.0f : 1.0f;
  body->CreateFixture(&fd);
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

// A fixture of another body near an object.
struct Near {
  double gap;             ///< free distance between the two shapes [m] (Box2D's GJK distance)
  Eigen::Vector2d n;      ///< unit direction from the object's closest point to the other's
  Eigen::Vector2d v;      ///< the other body's velocity [m/s] (0 for walls and obstacles)
};

// Every fixture of another body within `reach` of the object's footprint.
struct NearFixtures : b2QueryCallback {
  const b2Body* self = nullptr;
  double reach = 0.0;
  std::vector<Near> near;
  bool ReportFixture(b2Fixture* f) override {
    if (f->GetBody() == self) return true;
    for (const b2Fixture* mine = self->GetFixtureList(); mine; mine = mine->GetNext()) {
      b2DistanceInput in;
      in.proxyA.Set(mine->GetShape(), 0);
      in.proxyB.Set(f->GetShape(), 0);
      in.transformA = self->GetTransform();
      in.transformB = f->GetBody()->GetTransform();
      in.useRadii = true;
      b2SimplexCache cache;
      cache.count = 0;
      b2DistanceOutput out;
      b2Distance(&out, &cache, &in);
      const Eigen::Vector2d d(out.pointB.x - out.pointA.x, out.pointB.y - out.pointA.y);
      const b2Vec2 vo = f->GetBody()->GetLinearVelocity();
      if (out.distance <= reach && d.norm() > 0.0)
        near.push_back({out.distance, d.normalized(), Eigen::Vector2d(vo.x, vo.y)});
    }
    return true;
  }
};

std::vector<Near> nearFixtures(const b2World& world, const b2Body* body, double reach) {
  NearFixtures q;
  q.self = body;
  q.reach = reach;
  b2AABB box;
  box.lowerBound.Set(std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
  box.upperBound = -box.lowerBound;
  for (const b2Fixture* f = body->GetFixtureList(); f; f = f->GetNext()) {
    b2AABB a;
    f->GetShape()->ComputeAABB(&a, body->GetTransform(), 0);
    box.Combine(a);
  }
  const b2Vec2 r(static_cast<float>(reach), static_cast<float>(reach));
  box.lowerBound -= r;
  box.upperBound += r;
  world.QueryAABB(&q, box);
  return q.near;
}

// Clearance kept to what is ahead by an acceleration-limited walker [m].
constexpr double kStandOffM = 0.1;

// The commanded velocity v_cmd reached from v_now with an acceleration of at most a_max over
// dt: a velocity step longer than a_max dt is shortened to it.
Eigen::Vector2d accelerationLimited(const Eigen::Vector2d& v_now, const Eigen::Vector2d& v_cmd, double a_max,
                                    double dt) {
  const Eigen::Vector2d dv = v_cmd - v_now;
  const double n = dv.norm(), limit = a_max * dt;
  return n <= limit ? v_cmd : Eigen::Vector2d(v_now + dv * (limit / n));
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
  std::vector<b2Body*> bodies;         // one per moving object
  std::vector<double> heading;         // random-walk heading [rad]
  std::vector<std::size_t> waypoint;   // waypoints: index of the current target
  std::vector<slam::Rng> behaviour_rng;
  double dt = 0.0;
};

World::World(const Scenario& scenario, std::uint64_t run) : scenario_(scenario), physics_(new Physics) {
  const WorldConfig& wc = scenario.world;
  Physics& ph = *physics_;
  ph.dt = 1.0 / (scenario.camera.frame_rate * wc.physics.substeps);

  // Walls and obstacles: static Box2D bodies and solids for occlusion.
  for (const WallConfig& w : wc.walls) {
    const Eigen::Vector2d d = w.to - w.from;
    const Eigen::Vector2d mid = 0.5 * (w.from + w.to);
    const double yaw = std::atan2(d.y(), d.x());
    b2BodyDef bd;
    bd.type = b2_staticBody;
    bd.position.Set(static_cast<float>(mid.x()), static_cast<float>(mid.y()));
    bd.angle = static_cast<float>(yaw);
    b2Body* body = ph.world.CreateBody(&bd);
    Footprint fp;
    fp.shape = Footprint::Shape::Box;
    fp.size = Eigen::Vector2d(d.norm(), w.thickness);
    fp.height = w.height;
    attachFootprint(body, fp, 0.0, 0.0);
    static_solids_.push_back(footprintSolid(fp, mid, yaw, -1));
  }
  for (const ObstacleConfig& o : wc.obstacles) {
    b2BodyDef bd;
    bd.type = b2_staticBody;
    bd.position.Set(static_cast<float>(o.position.x()), static_cast<float>(o.position.y()));
    bd.angle = static_cast<float>(o.yaw);
    attachFootprint(ph.world.CreateBody(&bd), o.footprint, 0.0, 0.0);
    static_solids_.push_back(footprintSolid(o.footprint, o.position, o.yaw, -1));
  }

  // Moving objects: dynamic bodies. Friction is zero (no gravity, nothing to rub on);
  // `bounce` objects are perfectly elastic down to zero speed.
  for (std::size_t i = 0; i < wc.objects.size(); ++i) {
    const ObjectConfig& oc = wc.objects[i];
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position.Set(static_cast<float>(oc.position.x()), static_cast<float>(oc.position.y()));
    bd.angle = static_cast<float>(oc.yaw);
    bd.fixedRotation = oc.fixed_rotation;
    bd.allowSleep = false;
    bd.linearDamping = 0.0f;
    bd.angularDamping = 0.0f;
    const BehaviourConfig& b = oc.behaviour;
    if (b.type == BehaviourConfig::Type::Bounce ||
        (b.type == BehaviourConfig::Type::ConstantVelocity && b.start_after <= 0.0))
      bd.linearVelocity.Set(static_cast<float>(b.velocity.x()), static_cast<float>(b.velocity.y()));
    b2Body* body = ph.world.CreateBody(&bd);
    attachFootprint(body, oc.footprint, oc.density, b.type == BehaviourConfig::Type::Bounce ? 1.0 : 0.0);
    ph.bodies.push_back(body);
    ph.heading.push_back(oc.yaw);
    ph.waypoint.push_back(0);
    ph.behaviour_rng.emplace_back(scenario.seed, run, "behaviour/" + oc.name);
  }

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
    for (std::size_t i = 0; i < ph.bodies.size(); ++i) {
      b2Body* body = ph.bodies[i];
      const BehaviourConfig& b = scenario_.world.objects[i].behaviour;
      if (b.type != BehaviourConfig::Type::Bounce && time() + step * ph.dt < b.start_after) {
        body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
        continue;
      }
      if (b.max_accel > 0.0 && b.type != BehaviourConfig::Type::Bounce) {
        commandLimited(i);
        continue;
      }
      switch (b.type) {
        case BehaviourConfig::Type::ConstantVelocity:
          // Commanded every step: contacts can stop the object but not turn it.
          body->SetLinearVelocity(b2Vec2(static_cast<float>(b.velocity.x()), static_cast<float>(b.velocity.y())));
          break;
        case BehaviourConfig::Type::Waypoints: {
          std::size_t& k = ph.waypoint[i];
          if (k >= b.waypoints.size()) {
            body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
            break;
          }
          const b2Vec2 p = body->GetPosition();
          Eigen::Vector2d d = b.waypoints[k] - Eigen::Vector2d(p.x, p.y);
          // Reached when the next step would pass it.
          if (d.norm() <= b.speed * ph.dt) {
            k = k + 1;
            if (k >= b.waypoints.size() && b.loop) k = 0;
            if (k >= b.waypoints.size()) {
              body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
              break;
            }
            d = b.waypoints[k] - Eigen::Vector2d(p.x, p.y);
          }
          const Eigen::Vector2d v = d.norm() > 0.0 ? Eigen::Vector2d(b.speed * d.normalized()) : Eigen::Vector2d::Zero();
          body->SetLinearVelocity(b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())));
          break;
        }
        case BehaviourConfig::Type::RandomWalk: {
          // Heading diffuses as a Brownian motion; after a contact deflects the object the
          // walk continues from the direction it actually moves in.
          const b2Vec2 v = body->GetLinearVelocity();
          const double speed_now = std::hypot(v.x, v.y);
          if (speed_now > 0.2 * b.speed) ph.heading[i] = std::atan2(v.y, v.x);
          ph.heading[i] = wrapAngle(ph.heading[i] + b.heading_noise * std::sqrt(ph.dt) * ph.behaviour_rng[i].normal());
          body->SetLinearVelocity(b2Vec2(static_cast<float>(b.speed * std::cos(ph.heading[i])),
                                         static_cast<float>(b.speed * std::sin(ph.heading[i]))));
          break;
        }
        case BehaviourConfig::Type::Bounce:
          break;  // free flight, elastic contacts
      }
    }
    ph.world.Step(static_cast<float>(ph.dt), pc.velocity_iterations, pc.position_iterations);
  }
  ++frame_;
  readStates(false);
}

// A walker of bounded acceleration (behaviour.max_accel, docs/scenario-format.md): the
// behaviour's command is reached at no more than a_max, and the walker keeps clear of what is
// near by braking in time, so that no contact stops it within a step. Towards every fixture
// within its braking distance (closest-point distance g, direction n) the commanded velocity's
// component along n, relative to that body's velocity, is capped at sqrt(a_max (g - stand-off)),
// the closing speed from which it stops in the free distance at a_max / 2 (stand-off 0.1 m; the
// other half of the limit is left to the velocity's lag behind the command); the rest of the
// command, along the obstacle, is kept, so the walker slows down and slides past. The random
// walk also mirrors its heading off a surface it is heading for (or still moving towards)
// within that distance; its heading diffuses as without the limit (as its own state, no longer
// reset from the velocity) and the velocity follows it. A waypoint counts as reached within the
// braking distance of walking speed, v^2 / (2 a_max) (the corner is cut, as a person cuts it).
void World::commandLimited(std::size_t i) {
  Physics& ph = *physics_;
  b2Body* body = ph.bodies[i];
  const BehaviourConfig& b = scenario_.world.objects[i].behaviour;
  const double a = b.max_accel;
  const b2Vec2 vb = body->GetLinearVelocity();
  const Eigen::Vector2d v_now(vb.x, vb.y);
  const double walking = b.type == BehaviourConfig::Type::ConstantVelocity ? b.velocity.norm() : b.speed;
  const double top = std::max(v_now.norm(), walking);
  // Braking is planned at half the limit, a_max / 2, so that the other half is left to the
  // velocity, which lags the command (a random walk's heading turns faster than its velocity
  // follows): a closing speed c needs c^2 / a_max of distance. Another walker may come the
  // other way, a closing speed of twice the top speed.
  const auto near = nearFixtures(ph.world, body, kStandOffM + 4.0 * top * top / a + 2.0 * top * ph.dt);
  Eigen::Vector2d v_cmd = Eigen::Vector2d::Zero();
  switch (b.type) {
    case BehaviourConfig::Type::ConstantVelocity:
      v_cmd = b.velocity;
      break;
    case BehaviourConfig::Type::Waypoints: {
      std::size_t& k = ph.waypoint[i];
      if (k >= b.waypoints.size()) break;
      const b2Vec2 p = body->GetPosition();
      const double reach = std::max(b.speed * ph.dt, 0.5 * b.speed * b.speed / a);
      Eigen::Vector2d d = b.waypoints[k] - Eigen::Vector2d(p.x, p.y);
      if (d.norm() <= reach) {
        k = k + 1;
        if (k >= b.waypoints.size() && b.loop) k = 0;
        if (k >= b.waypoints.size()) break;
        d = b.waypoints[k] - Eigen::Vector2d(p.x, p.y);
      }
      if (d.norm() > 0.0) v_cmd = b.speed * d.normalized();
      break;
    }
    case BehaviourConfig::Type::RandomWalk: {
      double& h = ph.heading[i];
      h = wrapAngle(h + b.heading_noise * std::sqrt(ph.dt) * ph.behaviour_rng[i].normal());
      Eigen::Vector2d u(std::cos(h), std::sin(h));
      for (const Near& o : near) {
        const double towards = u.dot(o.n);
        const double closing = std::max(b.speed * towards, v_now.dot(o.n)) - o.v.dot(o.n);
        if (towards > 0.0 && closing > 0.0 && o.gap <= kStandOffM + closing * closing / a) {
          u -= 2.0 * towards * o.n;  // mirror the heading off the surface ahead
          h = std::atan2(u.y(), u.x());
        }
      }
      v_cmd = b.speed * u;
      break;
    }
    case BehaviourConfig::Type::Bounce:
      break;
  }
  for (const Near& o : near) {
    // The closing speed, relative to the other body, that can still stop in the gap (both
    // walkers brake, so each gets the whole gap: conservative for a pair).
    const double allowed = std::sqrt(a * std::max(0.0, o.gap - kStandOffM));
    const double closing = (v_cmd - o.v).dot(o.n);
    if (closing > allowed) v_cmd -= (closing - allowed) * o.n;
  }
  const Eigen::Vector2d v = accelerationLimited(v_now, v_cmd, a, ph.dt);
  body->SetLinearVelocity(b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())));
}

void World::readStates(bool first) {
  const double fps = scenario_.camera.frame_rate;
  for (std::size_t i = 0; i < physics_->bodies.size(); ++i) {
    const b2Body* body = physics_->bodies[i];
    ObjectState& s = objects_[i];
    const Eigen::Vector2d v_prev = s.v_w;
    const double w_prev = s.yaw_rate;
    s.p_w = Eigen::Vector2d(body->GetPosition().x, body->GetPosition().y);
    s.yaw = body->GetAngle();
    s.v_w = Eigen::Vector2d(body->GetLinearVelocity().x, body->GetLinearVelocity().y);
    s.yaw_rate = body->GetAngularVelocity();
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
