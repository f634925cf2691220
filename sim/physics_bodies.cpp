#include "sim/physics_bodies.hpp"

#include <box2d/box2d.h>

#include <cmath>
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
    : objects_(objects) {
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
