#include "sim/planar/robot_body.hpp"

#include <box2d/box2d.h>

#include <cmath>
#include <stdexcept>

#include "sim/physics_bodies.hpp"
#include "slam/planar/bicycle_motion.hpp"

namespace sim {

struct PlanarRobotBody::Physics {
  b2World world{b2Vec2(0.0f, 0.0f)};  // top view: no gravity in the ground plane
  b2Body* body = nullptr;
  std::vector<b2Fixture*> poles;      // pole i: landmark i
  std::vector<slam::Vec2> pole_centres;
  // The pose in double precision: Box2D's single-precision position and angle gather a bias
  // of rounding when the same small increment is added to a large coordinate step after step
  // (measured: 0.085 m and 0.011 rad off Huang's truth after ten loops). Free motion is
  // integrated here; in a substep with a contact the position is Box2D's.
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  double phi = 0.0;
  std::unique_ptr<MovingObjects> objects;  // robot.objects, after the robot in Box2D's body list
};

PlanarRobotBody::PlanarRobotBody(const slam::Vec3& start, const std::vector<WallConfig>& walls,
                                 const std::vector<ObstacleConfig>& obstacles, const PlanarRobotBodyOptions& options,
                                 const std::vector<ObjectConfig>& objects, std::uint64_t seed, std::uint64_t run)
    : physics_(new Physics), options_(options) {
  if (!(options.radius > 0.0)) throw std::invalid_argument("PlanarRobotBodyOptions.radius: expected > 0 m");
  if (options.substeps < 1) throw std::invalid_argument("PlanarRobotBodyOptions.substeps: expected >= 1");
  if (!(options.density > 0.0)) throw std::invalid_argument("PlanarRobotBodyOptions.density: expected > 0");
  for (const WallConfig& w : walls) addStaticWall(physics_->world, w);
  for (const ObstacleConfig& o : obstacles) addStaticFootprint(physics_->world, o.position, o.yaw, o.footprint);
  b2BodyDef bd;
  bd.type = b2_dynamicBody;
  bd.position.Set(static_cast<float>(start(0)), static_cast<float>(start(1)));
  bd.angle = static_cast<float>(start(2));
  bd.allowSleep = false;
  bd.bullet = true;
  bd.fixedRotation = true;  // a frictionless disc takes no torque from a contact: the heading is the controls'
  physics_->p = start.head<2>();
  physics_->phi = start(2);
  physics_->body = physics_->world.CreateBody(&bd);
  b2FixtureDef fd;
  b2CircleShape disc;
  disc.m_radius = static_cast<float>(options.radius);
  fd.shape = &disc;
  fd.density = static_cast<float>(options.density);
  fd.friction = 0.0f;
  // Collision categories: 1 the static solids and poles, 2 the robot, 4 the moving objects.
  constexpr std::uint16_t kRobot = 0x0002, kObjects = 0x0004;
  fd.filter.categoryBits = kRobot;
  if (!options.objects_collide) fd.filter.maskBits = static_cast<std::uint16_t>(0xFFFF & ~kObjects);
  physics_->body->CreateFixture(&fd);
  physics_->objects = std::make_unique<MovingObjects>(physics_->world, objects, seed, run, kObjects);
}

PlanarRobotBody::~PlanarRobotBody() = default;

void PlanarRobotBody::drive(const slam::Vec3& d, double dt) {
  // The control step's increment d (robot frame at its start) moves the pose to
  // odometryMotion(x, d): the body runs along that chord at constant velocity over the substeps
  // while the heading turns evenly, so the end of every free step is the motion model's pose.
  Physics& ph = *physics_;
  b2Body* b = ph.body;
  const int n = options_.substeps;
  const double h = dt / n;
  const Eigen::Vector2d chord = slam::rotation2(ph.phi) * d.head<2>();
  const Eigen::Vector2d p0 = ph.p;
  const double phi0 = ph.phi;
  bool touched = false, blocked = false, touched_object = false;
  for (int i = 0; i < n; ++i) {
    ph.objects->command(time_ + i * h, h);
    b->SetLinearVelocity(b2Vec2(static_cast<float>(chord.x() / dt), static_cast<float>(chord.y() / dt)));
    ph.world.Step(static_cast<float>(h), 8, 3);
    bool contact = false;
    for (const b2ContactEdge* c = b->GetContactList(); c; c = c->next)
      if (c->contact->IsTouching()) {
        contact = true;
        if (c->other->GetType() == b2_dynamicBody) touched_object = true;
      }
    // A contact, or Box2D's time of impact holding the body back before a contact forms: its
    // position off the free path by more than its single precision could make it (1 mm).
    const b2Vec2 q = b->GetPosition();
    const Eigen::Vector2d free_p = p0 + chord * (static_cast<double>(i + 1) / n);
    if (contact || (Eigen::Vector2d(q.x, q.y) - free_p).norm() > 1e-3) blocked = true;
    if (blocked) {
      // From the first contact of the step on, the position is Box2D's.
      ph.p = Eigen::Vector2d(q.x, q.y);
      touched = true;
    } else {
      ph.p = free_p;
    }
    ph.phi = slam::wrapAngle(phi0 + d(2) * (static_cast<double>(i + 1) / n));
    b->SetTransform(b2Vec2(static_cast<float>(ph.p.x()), static_cast<float>(ph.p.y())), static_cast<float>(ph.phi));
  }
  b->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
  if (touched) ++collision_steps_;
  if (touched_object) ++object_collision_steps_;
  // Time as steps x dt, not a running sum (whose rounding would move a start_after by a step).
  ++steps_;
  time_ = steps_ * dt;
}

std::vector<ObjectState> PlanarRobotBody::objectStates() const {
  const MovingObjects& mo = *physics_->objects;
  std::vector<ObjectState> s(mo.size());
  for (std::size_t i = 0; i < mo.size(); ++i) {
    s[i].p_w = mo.position(i);
    s[i].yaw = mo.yaw(i);
    s[i].v_w = mo.velocity(i);
    s[i].yaw_rate = mo.yawRate(i);
  }
  return s;
}

void PlanarRobotBody::driveUnicycle(double v, double w, double dt) { drive(slam::unicycleIncrement(v, w, dt), dt); }

void PlanarRobotBody::driveBicycle(double v, double gamma, double wheelbase, double dt) {
  drive(slam::bicycleIncrement(v, gamma, dt, wheelbase), dt);
}

void PlanarRobotBody::addPoles(const std::vector<slam::Vec2>& centres, double radius) {
  for (const slam::Vec2& c : centres) {
    b2BodyDef bd;
    bd.type = b2_staticBody;
    bd.position.Set(static_cast<float>(c.x()), static_cast<float>(c.y()));
    b2Body* b = physics_->world.CreateBody(&bd);
    b2CircleShape circle;
    circle.m_radius = static_cast<float>(radius);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.friction = 0.0f;
    physics_->poles.push_back(b->CreateFixture(&fd));
    physics_->pole_centres.push_back(c);
  }
}

namespace {

// The closest fixture a ray meets, other than the robot's own.
class ClosestHit : public b2RayCastCallback {
 public:
  explicit ClosestHit(const b2Body* robot) : robot_(robot) {}
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float fraction) override {
    if (fixture->GetBody() == robot_) return -1.0f;  // ignore, go on
    hit = fixture;
    best = fraction;
    return fraction;  // clip the ray here: only closer fixtures are reported from now on
  }
  const b2Body* robot_;
  b2Fixture* hit = nullptr;
  float best = 1.0f;
};

}  // namespace

bool PlanarRobotBody::occluded(const slam::Vec2& from, int pole) const {
  const slam::Vec2& c = physics_->pole_centres[static_cast<std::size_t>(pole)];
  ClosestHit cb(physics_->body);
  physics_->world.RayCast(&cb, b2Vec2(static_cast<float>(from.x()), static_cast<float>(from.y())),
                          b2Vec2(static_cast<float>(c.x()), static_cast<float>(c.y())));
  return cb.hit != nullptr && cb.hit != physics_->poles[static_cast<std::size_t>(pole)];
}

slam::Vec3 PlanarRobotBody::pose() const { return slam::Vec3(physics_->p.x(), physics_->p.y(), physics_->phi); }

}  // namespace sim
