#include "sim/physics_bodies.hpp"

#include <box2d/b2_distance.h>
#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sim {

namespace {

// A fixture of the footprint's shape (Box2D copies the shape, so locals suffice).
void attachFootprint(b2Body* body, const Footprint& fp, double density, double restitution,
                     std::uint16_t category = 0x0001) {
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
  fd.filter.categoryBits = category;
  body->CreateFixture(&fd);
}

double wrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }

b2Vec2 vec(const Eigen::Vector2d& v) { return b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())); }

// A fixture of another body near an object.
struct Near {
  double gap;             ///< free distance between the two shapes [m] (Box2D's GJK distance)
  Eigen::Vector2d n;      ///< unit direction from the object's closest point to the other's
  Eigen::Vector2d v;      ///< the other body's velocity [m/s] (0 for walls and obstacles)
};

// Two fixtures that Box2D's default contact filter lets collide (category and mask bits; no
// groups are used here): what does not collide with the object is not braked for.
bool collide(const b2Fixture* a, const b2Fixture* b) {
  const b2Filter& fa = a->GetFilterData();
  const b2Filter& fb = b->GetFilterData();
  return (fa.maskBits & fb.categoryBits) != 0 && (fa.categoryBits & fb.maskBits) != 0;
}

// Every fixture of another body within `reach` of the object's footprint.
struct NearFixtures : b2QueryCallback {
  const b2Body* self = nullptr;
  double reach = 0.0;
  std::vector<Near> near;
  bool ReportFixture(b2Fixture* f) override {
    if (f->GetBody() == self) return true;
    for (const b2Fixture* mine = self->GetFixtureList(); mine; mine = mine->GetNext()) {
      if (!collide(mine, f)) continue;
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

b2Body* addStaticFootprint(b2World& world, const Eigen::Vector2d& p, double yaw, const Footprint& fp) {
  b2BodyDef bd;
  bd.type = b2_staticBody;
  bd.position = vec(p);
  bd.angle = static_cast<float>(yaw);
  b2Body* body = world.CreateBody(&bd);
  attachFootprint(body, fp, 0.0, 0.0);
  return body;
}

b2Body* addStaticWall(b2World& world, const WallConfig& w, Eigen::Vector2d* centre, double* yaw) {
  const Eigen::Vector2d d = w.to - w.from;
  const Eigen::Vector2d mid = 0.5 * (w.from + w.to);
  const double a = std::atan2(d.y(), d.x());
  Footprint fp;
  fp.shape = Footprint::Shape::Box;
  fp.size = Eigen::Vector2d(d.norm(), w.thickness);
  fp.height = w.height;
  if (centre) *centre = mid;
  if (yaw) *yaw = a;
  return addStaticFootprint(world, mid, a, fp);
}

MovingObjects::MovingObjects(b2World& world, const std::vector<ObjectConfig>& objects, std::uint64_t seed,
                             std::uint64_t run, std::uint16_t category)
    : world_(world), objects_(objects) {
  // Dynamic bodies. Friction is zero (no gravity, nothing to rub on); `bounce` objects are
  // perfectly elastic down to zero speed.
  for (const ObjectConfig& oc : objects_) {
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = vec(oc.position);
    bd.angle = static_cast<float>(oc.yaw);
    bd.fixedRotation = oc.fixed_rotation;
    bd.allowSleep = false;
    bd.linearDamping = 0.0f;
    bd.angularDamping = 0.0f;
    const BehaviourConfig& b = oc.behaviour;
    if (b.type == BehaviourConfig::Type::Bounce ||
        (b.type == BehaviourConfig::Type::ConstantVelocity && b.start_after <= 0.0))
      bd.linearVelocity = vec(b.velocity);
    b2Body* body = world.CreateBody(&bd);
    attachFootprint(body, oc.footprint, oc.density, b.type == BehaviourConfig::Type::Bounce ? 1.0 : 0.0, category);
    bodies_.push_back(body);
    heading_.push_back(oc.yaw);
    waypoint_.push_back(0);
    rng_.emplace_back(seed, run, "behaviour/" + oc.name);
  }
}

void MovingObjects::command(double t, double dt) {
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    b2Body* body = bodies_[i];
    const BehaviourConfig& b = objects_[i].behaviour;
    if (b.type != BehaviourConfig::Type::Bounce && t < b.start_after) {
      body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
      continue;
    }
    if (b.max_accel > 0.0 && b.type != BehaviourConfig::Type::Bounce) {
      commandLimited(i, dt);
      continue;
    }
    switch (b.type) {
      case BehaviourConfig::Type::ConstantVelocity:
        body->SetLinearVelocity(vec(b.velocity));
        break;
      case BehaviourConfig::Type::Waypoints: {
        std::size_t& k = waypoint_[i];
        if (k >= b.waypoints.size()) {
          body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
          break;
        }
        const b2Vec2 p = body->GetPosition();
        Eigen::Vector2d d = b.waypoints[k] - Eigen::Vector2d(p.x, p.y);
        // Reached when the next step would pass it.
        if (d.norm() <= b.speed * dt) {
          k = k + 1;
          if (k >= b.waypoints.size() && b.loop) k = 0;
          if (k >= b.waypoints.size()) {
            body->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
            break;
          }
          d = b.waypoints[k] - Eigen::Vector2d(p.x, p.y);
        }
        const Eigen::Vector2d v = d.norm() > 0.0 ? Eigen::Vector2d(b.speed * d.normalized()) : Eigen::Vector2d::Zero();
        body->SetLinearVelocity(vec(v));
        break;
      }
      case BehaviourConfig::Type::RandomWalk: {
        // The heading diffuses as a Brownian motion; after a contact deflects the object the
        // walk continues from the direction it actually moves in.
        const b2Vec2 v = body->GetLinearVelocity();
        const double speed_now = std::hypot(v.x, v.y);
        if (speed_now > 0.2 * b.speed) heading_[i] = std::atan2(v.y, v.x);
        heading_[i] = wrapAngle(heading_[i] + b.heading_noise * std::sqrt(dt) * rng_[i].normal());
        body->SetLinearVelocity(b2Vec2(static_cast<float>(b.speed * std::cos(heading_[i])),
                                       static_cast<float>(b.speed * std::sin(heading_[i]))));
        break;
      }
      case BehaviourConfig::Type::Bounce:
        break;  // free flight, elastic contacts
    }
  }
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
void MovingObjects::commandLimited(std::size_t i, double dt) {
  b2Body* body = bodies_[i];
  const BehaviourConfig& b = objects_[i].behaviour;
  const double a = b.max_accel;
  const b2Vec2 vb = body->GetLinearVelocity();
  const Eigen::Vector2d v_now(vb.x, vb.y);
  const double walking = b.type == BehaviourConfig::Type::ConstantVelocity ? b.velocity.norm() : b.speed;
  const double top = std::max(v_now.norm(), walking);
  // Braking is planned at half the limit, a_max / 2, so that the other half is left to the
  // velocity, which lags the command (a random walk's heading turns faster than its velocity
  // follows): a closing speed c needs c^2 / a_max of distance. Another walker may come the
  // other way, a closing speed of twice the top speed.
  const auto near = nearFixtures(world_, body, kStandOffM + 4.0 * top * top / a + 2.0 * top * dt);
  Eigen::Vector2d v_cmd = Eigen::Vector2d::Zero();
  switch (b.type) {
    case BehaviourConfig::Type::ConstantVelocity:
      v_cmd = b.velocity;
      break;
    case BehaviourConfig::Type::Waypoints: {
      std::size_t& k = waypoint_[i];
      if (k >= b.waypoints.size()) break;
      const b2Vec2 p = body->GetPosition();
      const double reach = std::max(b.speed * dt, 0.5 * b.speed * b.speed / a);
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
      double& h = heading_[i];
      h = wrapAngle(h + b.heading_noise * std::sqrt(dt) * rng_[i].normal());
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
  const Eigen::Vector2d v = accelerationLimited(v_now, v_cmd, a, dt);
  body->SetLinearVelocity(b2Vec2(static_cast<float>(v.x()), static_cast<float>(v.y())));
}

Eigen::Vector2d MovingObjects::position(std::size_t i) const {
  const b2Vec2 p = bodies_[i]->GetPosition();
  return Eigen::Vector2d(p.x, p.y);
}
double MovingObjects::yaw(std::size_t i) const { return bodies_[i]->GetAngle(); }
Eigen::Vector2d MovingObjects::velocity(std::size_t i) const {
  const b2Vec2 v = bodies_[i]->GetLinearVelocity();
  return Eigen::Vector2d(v.x, v.y);
}
double MovingObjects::yawRate(std::size_t i) const { return bodies_[i]->GetAngularVelocity(); }

}  // namespace sim
