// sim::World: objects follow their behaviours, collide with walls, and the generated points
// lie where the scenario says. Scenarios are built in code here (the loader has its own tests).
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/world.hpp"

namespace {

sim::Scenario pen(double half = 3.0) {
  sim::Scenario s;
  s.duration = 20.0;
  s.camera.frame_rate = 30.0;
  const Eigen::Vector2d c[4] = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};
  for (int i = 0; i < 4; ++i) {
    sim::WallConfig w;
    w.from = c[i];
    w.to = c[(i + 1) % 4];
    w.thickness = 0.2;
    s.world.walls.push_back(w);
  }
  return s;
}

sim::ObjectConfig object(const std::string& name, sim::BehaviourConfig::Type type) {
  sim::ObjectConfig o;
  o.name = name;
  o.footprint.shape = sim::Footprint::Shape::Circle;
  o.footprint.radius = 0.25;
  o.footprint.height = 1.7;
  o.behaviour.type = type;
  return o;
}

}  // namespace

TEST_CASE("constant velocity: the object moves v t until it meets a wall, and stops there", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObjectConfig o = object("w", sim::BehaviourConfig::Type::ConstantVelocity);
  o.position = Eigen::Vector2d(-2.0, 0.0);
  o.behaviour.velocity = Eigen::Vector2d(1.0, 0.0);
  s.world.objects.push_back(o);
  sim::World world(s, 0);
  for (int k = 0; k < 60; ++k) world.advanceFrame();  // 2 s: at x = 0
  // Box2D integrates in single precision: 1e-4 m over 2 s is its rounding, not ours.
  CHECK(world.objects()[0].p_w.x() == Approx(0.0).margin(1e-4));
  CHECK(world.objects()[0].p_w.y() == Approx(0.0).margin(1e-4));
  CHECK(world.objects()[0].v_w.x() == Approx(1.0).margin(1e-4));
  for (int k = 0; k < 150; ++k) world.advanceFrame();  // would be at x = 5 without the wall
  // Wall inner face at x = 3 - 0.1; the circle's centre stops one radius before it
  // (Box2D keeps a linear slop of 5 mm).
  const double x = world.objects()[0].p_w.x();
  CHECK(x < 2.9 - 0.25 + 0.01);
  CHECK(x > 2.9 - 0.25 - 0.02);
}

TEST_CASE("waypoints: the object visits every waypoint in order at its speed", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObjectConfig o = object("w", sim::BehaviourConfig::Type::Waypoints);
  o.position = Eigen::Vector2d(0.0, 0.0);
  o.behaviour.waypoints = {{2.0, 0.0}, {2.0, 2.0}, {-1.0, 1.0}};
  o.behaviour.speed = 0.8;
  o.behaviour.loop = false;
  s.world.objects.push_back(o);
  sim::World world(s, 0);
  std::vector<double> closest(3, 1e9);
  std::vector<int> when(3, -1);
  for (int k = 0; k < 600; ++k) {
    world.advanceFrame();
    for (int i = 0; i < 3; ++i) {
      const double d = (world.objects()[0].p_w - o.behaviour.waypoints[i]).norm();
      if (d < closest[i]) closest[i] = d, when[i] = k;
    }
    const double speed = world.objects()[0].v_w.norm();
    CHECK((speed == Approx(0.8).margin(1e-3) || speed < 1e-6));
  }
  for (int i = 0; i < 3; ++i) CHECK(closest[i] < 0.8 / 240.0 + 1e-3);
  CHECK(when[0] < when[1]);
  CHECK(when[1] < when[2]);
  // Not looping: it stops at the last waypoint.
  CHECK((world.objects()[0].p_w - o.behaviour.waypoints[2]).norm() < 0.01);
  CHECK(world.objects()[0].v_w.norm() < 1e-6);
}

TEST_CASE("random walk keeps its speed, turns, and stays inside the walls", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObjectConfig o = object("rw", sim::BehaviourConfig::Type::RandomWalk);
  o.behaviour.speed = 1.0;
  o.behaviour.heading_noise = 1.0;
  s.world.objects.push_back(o);
  sim::World world(s, 0);
  double turned = 0.0, prev = 0.0;
  for (int k = 0; k < 900; ++k) {
    world.advanceFrame();
    const auto& st = world.objects()[0];
    CHECK(std::abs(st.p_w.x()) < 2.9);
    CHECK(std::abs(st.p_w.y()) < 2.9);
    const double h = std::atan2(st.v_w.y(), st.v_w.x());
    if (k > 0) turned += std::abs(std::remainder(h - prev, 2 * M_PI));
    prev = h;
  }
  CHECK(turned > 2.0);  // 30 s of heading diffusion at 1 rad/sqrt(s): several radians
}

TEST_CASE("bounce: elastic objects reflect off walls and keep their speed", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObjectConfig o = object("b", sim::BehaviourConfig::Type::Bounce);
  o.behaviour.velocity = Eigen::Vector2d(1.5, 0.7);
  s.world.objects.push_back(o);
  sim::World world(s, 0);
  int x_reversals = 0;
  double vx_prev = 1.5;
  for (int k = 0; k < 600; ++k) {
    world.advanceFrame();
    const auto& st = world.objects()[0];
    CHECK(std::abs(st.p_w.x()) < 2.9 - 0.25 + 0.01);
    CHECK(std::abs(st.p_w.y()) < 2.9 - 0.25 + 0.01);
    CHECK(st.v_w.norm() == Approx(std::hypot(1.5, 0.7)).epsilon(0.01));
    if (st.v_w.x() * vx_prev < 0) ++x_reversals;
    vx_prev = st.v_w.x();
  }
  // 20 s at |vx| = 1.5 across a 5.3 m free width: about 5 reflections in x.
  CHECK(x_reversals >= 4);
  CHECK(x_reversals <= 7);
}

TEST_CASE("objects collide with each other", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObjectConfig a = object("a", sim::BehaviourConfig::Type::Bounce);
  a.position = Eigen::Vector2d(-1, 0);
  a.behaviour.velocity = Eigen::Vector2d(1, 0);
  sim::ObjectConfig b = a;
  b.name = "b";
  b.position = Eigen::Vector2d(1, 0);
  b.behaviour.velocity = Eigen::Vector2d(-1, 0);
  s.world.objects = {a, b};
  sim::World world(s, 0);
  double min_gap = 1e9;
  for (int k = 0; k < 60; ++k) {
    world.advanceFrame();
    min_gap = std::min(min_gap, (world.objects()[0].p_w - world.objects()[1].p_w).norm());
  }
  CHECK(min_gap > 0.5 - 0.02);                  // never overlap beyond Box2D's slop
  CHECK(world.objects()[0].v_w.x() < -0.9);     // equal masses exchange velocities
  CHECK(world.objects()[1].v_w.x() > 0.9);
}

TEST_CASE("generated points lie on their surfaces, ids are unique and ordered", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObstacleConfig ob;
  ob.footprint.shape = sim::Footprint::Shape::Box;
  ob.footprint.size = Eigen::Vector2d(1.0, 0.6);
  ob.footprint.height = 0.8;
  ob.position = Eigen::Vector2d(1.0, -1.0);
  ob.yaw = 0.3;
  s.world.obstacles.push_back(ob);
  sim::PointSetConfig walls, obst, ground;
  walls.where = sim::PointSetConfig::Where::Walls;
  walls.count = 200;
  obst.where = sim::PointSetConfig::Where::Obstacles;
  obst.count = 50;
  ground.where = sim::PointSetConfig::Where::Ground;
  ground.count = 30;
  ground.min = Eigen::Vector3d(-1, -2, 0);
  ground.max = Eigen::Vector3d(2, 2, 0);
  s.world.points = {walls, obst, ground};
  sim::ObjectConfig o = object("c", sim::BehaviourConfig::Type::Bounce);
  o.feature_count = 25;
  o.position = Eigen::Vector2d(-1.0, 1.0);
  s.world.objects.push_back(o);
  sim::World world(s, 0);
  const auto& pts = world.staticPoints();
  REQUIRE(pts.size() == 280);
  for (std::size_t i = 0; i < pts.size(); ++i) CHECK(pts[i].id == static_cast<int>(i));
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d& p = pts[i].p_w;
    // On a face of the square pen's walls: |x| or |y| equals 3 +- 0.1.
    const bool on_x_wall = std::abs(std::abs(std::abs(p.x()) - 3.0) - 0.1) < 1e-9 && std::abs(p.y()) <= 3.0;
    const bool on_y_wall = std::abs(std::abs(std::abs(p.y()) - 3.0) - 0.1) < 1e-9 && std::abs(p.x()) <= 3.0;
    CHECK((on_x_wall || on_y_wall));
    CHECK(p.z() >= 0.0);
    CHECK(p.z() <= 2.5);
  }
  for (int i = 200; i < 250; ++i) {
    // In the obstacle frame the point is on the box's lateral surface.
    const Eigen::Vector3d q = Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitZ()) *
                              (pts[i].p_w - Eigen::Vector3d(1.0, -1.0, 0.0));
    const double on_x = std::abs(std::abs(q.x()) - 0.5), on_y = std::abs(std::abs(q.y()) - 0.3);
    CHECK(std::min(on_x, on_y) < 1e-9);
    CHECK(std::abs(q.x()) <= 0.5 + 1e-9);
    CHECK(std::abs(q.y()) <= 0.3 + 1e-9);
  }
  for (int i = 250; i < 280; ++i) CHECK(pts[i].p_w.z() == 0.0);
  REQUIRE(world.objectFeatures().size() == 25);
  for (const auto& f : world.objectFeatures()) {
    CHECK(f.id >= 280);
    CHECK(f.p_o.head<2>().norm() == Approx(0.25).margin(1e-12));
    CHECK((world.featurePosition(f).head<2>() - world.objects()[0].p_w).norm() == Approx(0.25).margin(1e-6));
  }
}

TEST_CASE("the world is deterministic: same seed same states, bit for bit", "[world][unit]") {
  sim::Scenario s = pen();
  sim::ObjectConfig o = object("rw", sim::BehaviourConfig::Type::RandomWalk);
  s.world.objects.push_back(o);
  sim::ObjectConfig b = object("b", sim::BehaviourConfig::Type::Bounce);
  b.position = Eigen::Vector2d(1, 1);
  b.behaviour.velocity = Eigen::Vector2d(-1, 0.3);
  s.world.objects.push_back(b);
  sim::World w1(s, 0), w2(s, 0), w3(s, 1);
  bool differs = false;
  for (int k = 0; k < 300; ++k) {
    w1.advanceFrame();
    w2.advanceFrame();
    w3.advanceFrame();
    for (int i = 0; i < 2; ++i) {
      CHECK(w1.objects()[i].p_w == w2.objects()[i].p_w);
      CHECK(w1.objects()[i].v_w == w2.objects()[i].v_w);
    }
    differs = differs || w1.objects()[0].p_w != w3.objects()[0].p_w;
  }
  CHECK(differs);  // another run index gives another random walk
}

namespace {

// Largest frame-to-frame acceleration |v_k - v_(k-1)| * frame rate of each object over `frames`.
std::vector<double> largestAcceleration(const sim::Scenario& s, int frames) {
  sim::World world(s, 0);
  std::vector<double> a(s.world.objects.size(), 0.0);
  std::vector<Eigen::Vector2d> v;  // from the initial state (a constant_velocity object starts moving)
  for (const sim::ObjectState& o : world.objects()) v.push_back(o.v_w);
  for (int k = 0; k < frames; ++k) {
    world.advanceFrame();
    for (std::size_t i = 0; i < a.size(); ++i) {
      a[i] = std::max(a[i], (world.objects()[i].v_w - v[i]).norm() * s.camera.frame_rate);
      v[i] = world.objects()[i].v_w;
    }
  }
  return a;
}

}  // namespace

TEST_CASE("max_accel: walkers brake and turn at no more than it, where without it contacts stop them within a frame",
          "[world][unit]") {
  // A walker into a wall, one on a waypoint loop with right-angle corners, a random walk in a
  // small pen, and two walkers heading for each other: every behaviour and both kinds of
  // obstacle. Box2D integrates in single precision, so the bound holds to 1e-3 of it.
  sim::Scenario s = pen(2.0);
  sim::ObjectConfig cv = object("cv", sim::BehaviourConfig::Type::ConstantVelocity);
  cv.position = Eigen::Vector2d(-1.0, -1.5);
  cv.behaviour.velocity = Eigen::Vector2d(1.0, 0.0);
  sim::ObjectConfig wp = object("wp", sim::BehaviourConfig::Type::Waypoints);
  wp.position = Eigen::Vector2d(-1.0, 1.0);
  wp.behaviour.waypoints = {{1.0, 1.0}, {1.0, -0.5}, {-1.0, -0.5}};
  wp.behaviour.speed = 0.8;
  sim::ObjectConfig rw = object("rw", sim::BehaviourConfig::Type::RandomWalk);
  rw.behaviour.speed = 1.0;
  rw.behaviour.heading_noise = 1.0;
  rw.position = Eigen::Vector2d(0.0, 0.2);
  s.world.objects = {cv, wp, rw};
  const std::vector<double> free = largestAcceleration(s, 600);
  CHECK(free[0] > 20.0);  // stopped by the wall within one frame: 1 m/s in 1/30 s
  CHECK(free[1] > 20.0);  // a right-angle corner: 0.8 sqrt(2) m/s in one frame
  for (auto& o : s.world.objects) o.behaviour.max_accel = 2.0;
  const std::vector<double> limited = largestAcceleration(s, 600);
  for (std::size_t i = 0; i < limited.size(); ++i) {
    INFO(s.world.objects[i].name << ": " << free[i] << " m/s^2 without the limit, " << limited[i] << " with");
    CHECK(limited[i] <= 2.0 * (1.0 + 1e-3));
  }

  sim::World world(s, 0);
  double turned = 0.0, prev = 0.0, closest_corner = 1e9;
  for (int k = 0; k < 600; ++k) {
    world.advanceFrame();
    const auto& r = world.objects()[2];
    CHECK(std::abs(r.p_w.x()) < 1.9);
    CHECK(std::abs(r.p_w.y()) < 1.9);
    const double h = std::atan2(r.v_w.y(), r.v_w.x());
    if (k > 0) turned += std::abs(std::remainder(h - prev, 2 * M_PI));
    prev = h;
    closest_corner = std::min(closest_corner, (world.objects()[1].p_w - Eigen::Vector2d(1.0, -0.5)).norm());
  }
  // The wall at x = 1.9 (inner face): the circle stops its radius plus the 0.1 m stand-off
  // before it, at rest.
  CHECK(world.objects()[0].p_w.x() == Approx(1.9 - 0.25 - 0.1).margin(0.02));
  CHECK(world.objects()[0].v_w.norm() < 1e-3);
  // The corner is cut, from within the braking distance v^2 / (2 a) = 0.16 m, but visited.
  CHECK(closest_corner < 0.8 * 0.8 / (2 * 2.0) + 0.05);
  CHECK(turned > 2.0);  // the heading still diffuses

  SECTION("two walkers heading for each other stop short of a contact") {
    sim::Scenario t = pen(3.0);
    sim::ObjectConfig a = object("a", sim::BehaviourConfig::Type::ConstantVelocity);
    a.position = Eigen::Vector2d(-1.5, 0.0);
    a.behaviour.velocity = Eigen::Vector2d(1.0, 0.0);
    sim::ObjectConfig b = a;
    b.name = "b";
    b.position = Eigen::Vector2d(1.5, 0.0);
    b.behaviour.velocity = Eigen::Vector2d(-1.0, 0.0);
    t.world.objects = {a, b};
    CHECK(largestAcceleration(t, 120)[0] > 20.0);
    for (auto& o : t.world.objects) o.behaviour.max_accel = 2.0;
    const std::vector<double> l = largestAcceleration(t, 120);
    CHECK(l[0] <= 2.0 * (1.0 + 1e-3));
    CHECK(l[1] <= 2.0 * (1.0 + 1e-3));
    sim::World w(t, 0);
    for (int k = 0; k < 120; ++k) w.advanceFrame();
    const double gap = (w.objects()[0].p_w - w.objects()[1].p_w).norm() - 0.5;
    CHECK(gap > 0.05);
    CHECK(gap < 0.3);
  }
}
