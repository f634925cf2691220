// The scenario file's schema (sim/scenario_schema.hpp): one read* function per section,
// each reading its keys through a MapReader with the key's unit, range and default, then
// the checks that need more than one section (checkCrossRefs).

#include "sim/scenario_schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sim/scenario_geometry.hpp"
#include "sim/scenario_limits.hpp"
#include "sim/utf8.hpp"
#include "slam/geometry/so3.hpp"

namespace sim::yaml {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;  // degrees -> radians

/// What later checks need to know about places in the file.
struct CrossRefs {
  struct Ref {
    YAML::Mark mark;
    std::string path;
    std::string value;
  };
  std::optional<Ref> trajectory_body;
  std::vector<Ref> points_on_walls, points_on_obstacles;
};

/// False (and reported) when `list` has more than `limit` items.
bool withinLimit(MapReader& r, const YAML::Node& list, const std::string& key, std::size_t limit) {
  if (list.size() <= limit) return true;
  r.diag().error(list.Mark(), r.at(key),
                 "has " + std::to_string(list.size()) + " items; at most " + std::to_string(limit) +
                     " (slambot's limit for this size, docs/scenario-format.md \"Limits\")");
  return false;
}

void readIntrinsics(MapReader& r, slam::Pinhole& k) {
  r.number("fx", k.fx, above(0), Need::Required);
  r.number("fy", k.fy, above(0), Need::Required);
  r.number("cx", k.cx, any(), Need::Required);
  r.number("cy", k.cy, any(), Need::Required);
  r.integer("width", k.width, 1, Need::Required, kMaxImageSide);
  r.integer("height", k.height, 1, Need::Required, kMaxImageSide);
  r.finish();
}

/// Orientation of static and linear trajectories: yaw/pitch/roll, or look_at (+ roll).
void readStartOrientation(MapReader& r, TrajectoryConfig& t) {
  const bool have_look_at = r.has("look_at");
  for (const char* k : {"yaw_deg", "pitch_deg"})
    if (have_look_at && r.has(k))
      r.diag().error(r.keyMark(k), r.at(k), "cannot be given together with look_at (look_at sets yaw and pitch)");
  r.number("yaw_deg", t.start.yaw, any(), Need::Optional, kDeg);
  r.number("pitch_deg", t.start.pitch, closed(-90, 90), Need::Optional, kDeg);
  r.number("roll_deg", t.start.roll, any(), Need::Optional, kDeg);
  Eigen::Vector3d target;
  if (r.vec3("look_at", target)) {
    const Eigen::Vector3d dir = target - t.start.position;
    if (dir.head<2>().norm() <= 1e-9 * std::max(1.0, dir.norm()))
      r.diag().error(r.get("look_at").Mark(), r.at("look_at"),
                     "look_at must not be straight above, below or at position (yaw would be undefined)");
    else
      t.look_at = target;
  }
}

void readTrajectory(MapReader& r, TrajectoryConfig& t, CrossRefs& refs) {
  static const std::vector<std::string> kAllKeys = {
      "position", "yaw_deg", "pitch_deg", "roll_deg", "look_at", "velocity", "center", "radius",
      "height", "angular_rate_deg", "start_angle_deg", "waypoints", "body", "mount_offset", "mount_pitch_deg"};
  using T = TrajectoryConfig::Type;
  std::string type;
  if (!r.choice<T>("type", t.type,
                   {{"static", T::Static}, {"linear", T::Linear}, {"orbit", T::Orbit},
                    {"waypoints", T::Waypoints}, {"body", T::Body}},
                   Need::Required, &type)) {
    r.allow(kAllKeys);  // without a type we cannot tell which keys belong
    r.finish();
    return;
  }
  r.variant(kAllKeys, "trajectory type '" + type + "'");
  switch (t.type) {
    case T::Static:
    case T::Linear:
      r.vec3("position", t.start.position, Need::Required);
      readStartOrientation(r, t);
      if (t.type == T::Linear) r.vec3("velocity", t.velocity, Need::Required);
      break;
    case T::Orbit:
      r.vec3("center", t.center, Need::Required);
      r.number("radius", t.radius, above(0), Need::Required);
      r.number("height", t.height);
      r.number("angular_rate_deg", t.angular_rate, any(), Need::Required, kDeg);
      r.number("start_angle_deg", t.start_angle, any(), Need::Optional, kDeg);
      break;
    case T::Waypoints: {
      const YAML::Node list = r.list("waypoints", "waypoints {t, position, yaw_deg, pitch_deg, roll_deg}", Need::Required);
      if (!list.IsDefined() || !withinLimit(r, list, "waypoints", kMaxListItems)) break;
      if (list.size() < 2)
        r.diag().error(list.Mark(), r.at("waypoints"), "expected at least 2 waypoints, got " + std::to_string(list.size()));
      std::optional<double> prev_t;
      forEach(list, r.at("waypoints"), [&](const YAML::Node& item, const std::string& path, std::size_t) {
        auto w = MapReader::open(r.diag(), item, path);
        if (!w) return;
        PoseKey key;
        if (w->number("t", key.t, atLeast(0), Need::Required)) {
          if (prev_t && !(key.t > *prev_t))
            r.diag().error(w->get("t").Mark(), w->at("t"),
                           "waypoint times must be strictly increasing; got " + fmt(key.t) + " after " + fmt(*prev_t));
          prev_t = key.t;
        }
        w->vec3("position", key.position, Need::Required);
        w->number("yaw_deg", key.yaw, any(), Need::Optional, kDeg);
        w->number("pitch_deg", key.pitch, exclusive(-89, 89), Need::Optional, kDeg);
        w->number("roll_deg", key.roll, any(), Need::Optional, kDeg);
        w->finish();
        t.waypoints.push_back(key);
      });
      break;
    }
    case T::Body: {
      if (r.text("body", t.body, Need::Required))
        refs.trajectory_body = CrossRefs::Ref{r.get("body").Mark(), r.at("body"), t.body};
      r.vec3("mount_offset", t.mount_offset);
      r.number("mount_pitch_deg", t.mount_pitch, exclusive(-89, 89), Need::Optional, kDeg);
      break;
    }
  }
  r.finish();
}

void readJitter(MapReader& r, JitterConfig& j, std::optional<double> frame_rate) {
  static const std::vector<std::string> kAllKeys = {"translation_mm", "rotation_deg", "band_hz", "components",
                                                    "linear_acc", "angular_acc"};
  using J = JitterConfig::Type;
  std::string type = "sinusoids";
  if (r.has("type") && !r.choice<J>("type", j.type, {{"sinusoids", J::Sinusoids}, {"process_model", J::ProcessModel}},
                                    Need::Optional, &type)) {
    r.allow(kAllKeys);  // without a type we cannot tell which keys belong
    r.finish();
    return;
  }
  r.variant(kAllKeys, "jitter type '" + type + "'");
  if (j.type == J::ProcessModel) {
    // The same keys, units and meaning as estimator.process_noise, so that the filter can be
    // given the truth's figures: per frame interval dt the velocity gains an impulse of sd
    // linear_acc * dt (angular velocity: angular_acc * dt) per axis.
    r.number("linear_acc", j.linear_acc, atLeast(0));
    r.number("angular_acc", j.angular_acc, atLeast(0));
    r.finish();
    return;
  }
  r.number("translation_mm", j.translation_rms, atLeast(0), Need::Optional, 1e-3);
  r.number("rotation_deg", j.rotation_rms, atLeast(0), Need::Optional, kDeg);
  const YAML::Node band = r.get("band_hz");
  double b[2];
  if (band.IsDefined() && readNumbers(r.diag(), band, r.at("band_hz"), b, 2)) {
    const double nyquist = frame_rate ? *frame_rate / 2 : INFINITY;
    if (!(b[0] > 0 && b[0] < b[1] && b[1] < nyquist))
      r.diag().error(band.Mark(), r.at("band_hz"),
                     "must satisfy 0 < low < high < " + (frame_rate ? fmt(nyquist) + " Hz (Nyquist, frame_rate / 2)" : std::string("Nyquist")) +
                         ", got [" + fmt(b[0]) + ", " + fmt(b[1]) + "]");
    j.band_low = b[0];
    j.band_high = b[1];
  }
  r.integer("components", j.components, 1, Need::Optional, kMaxJitterComponents);
  r.finish();
}

void readCamera(MapReader& r, CameraConfig& c, CrossRefs& refs) {
  if (auto k = r.section("intrinsics", Need::Required)) readIntrinsics(*k, c.intrinsics);
  // The jitter band is checked against the frame rate only when that is valid.
  std::optional<double> frame_rate;
  if (!r.has("frame_rate") || r.number("frame_rate", c.frame_rate, above(0))) frame_rate = c.frame_rate;
  if (auto t = r.section("trajectory", Need::Required)) readTrajectory(*t, c.trajectory, refs);
  if (auto j = r.section("jitter")) readJitter(*j, c.jitter, frame_rate);
  r.finish();
}

/// shape, size | radius, height of obstacles and objects.
void readFootprint(MapReader& r, Footprint& f) {
  using S = Footprint::Shape;
  std::string shape = "box";
  r.choice<S>("shape", f.shape, {{"box", S::Box}, {"circle", S::Circle}}, Need::Optional, &shape);
  if (f.shape == S::Box)
    r.vec2("size", f.size, Need::Optional, above(0));
  else
    r.number("radius", f.radius, above(0));
  r.number("height", f.height, above(0));
  r.variant({"size", "radius"}, "shape '" + shape + "'");
}

/// Reports a name given twice in one list (names are looked up by the engine and the CLI).
void checkUniqueName(Diagnostics& d, std::map<std::string, int>& seen, const std::string& name,
                     const YAML::Mark& mark, const std::string& path, const std::string& what) {
  auto [it, fresh] = seen.emplace(name, mark.line + 1);
  if (!fresh)
    d.error(mark, path, "duplicate " + what + " name '" + name + "' (first given at line " + std::to_string(it->second) + ")");
}

void readPointSet(MapReader& r, PointSetConfig& p, CrossRefs& refs) {
  static const std::vector<std::string> kAllKeys = {"points", "count", "min", "max"};
  using W = PointSetConfig::Where;
  std::string type;
  if (!r.choice<W>("type", p.where,
                   {{"explicit", W::Explicit}, {"walls", W::Walls}, {"obstacles", W::Obstacles},
                    {"ground", W::Ground}, {"volume", W::Volume}},
                   Need::Required, &type)) {
    r.allow(kAllKeys);
    r.finish();
    return;
  }
  r.variant(kAllKeys, "point set type '" + type + "'");
  const CrossRefs::Ref ref{r.get("type").Mark(), r.at("type"), type};
  switch (p.where) {
    case W::Explicit: {
      const YAML::Node list = r.list("points", "points [x, y, z]", Need::Required);
      if (!list.IsDefined() || !withinLimit(r, list, "points", kMaxPointSetCount)) break;
      if (list.size() == 0) r.diag().error(list.Mark(), r.at("points"), "expected at least 1 point");
      forEach(list, r.at("points"), [&](const YAML::Node& item, const std::string& path, std::size_t) {
        Eigen::Vector3d q;
        if (readVec3(r.diag(), item, path, q)) p.points.push_back(q);
      });
      break;
    }
    case W::Walls:
    case W::Obstacles:
      r.integer("count", p.count, 0, Need::Required, kMaxPointSetCount);
      (p.where == W::Walls ? refs.points_on_walls : refs.points_on_obstacles).push_back(ref);
      break;
    case W::Ground: {
      r.integer("count", p.count, 0, Need::Required, kMaxPointSetCount);
      Eigen::Vector2d lo, hi;
      const bool ok = r.vec2("min", lo, Need::Required) & r.vec2("max", hi, Need::Required);
      if (ok && !(lo.array() < hi.array()).all())
        r.diag().error(r.get("max").Mark(), r.at("max"), "must be greater than min in x and y");
      p.min = {lo.x(), lo.y(), 0.0};
      p.max = {hi.x(), hi.y(), 0.0};
      break;
    }
    case W::Volume: {
      r.integer("count", p.count, 0, Need::Required, kMaxPointSetCount);
      const bool ok = r.vec3("min", p.min, Need::Required) & r.vec3("max", p.max, Need::Required);
      if (ok && !(p.min.array() < p.max.array()).all())
        r.diag().error(r.get("max").Mark(), r.at("max"), "must be greater than min in x, y and z");
      break;
    }
  }
  r.finish();
}

void readWall(MapReader& r, WallConfig& w, std::map<std::string, int>& names) {
  if (r.text("name", w.name)) checkUniqueName(r.diag(), names, w.name, r.get("name").Mark(), r.at("name"), "wall");
  const bool ok = r.vec2("from", w.from, Need::Required) & r.vec2("to", w.to, Need::Required);
  if (ok && w.from == w.to) r.diag().error(r.get("to").Mark(), r.at("to"), "wall has zero length (from == to)");
  r.number("height", w.height, above(0));
  r.number("thickness", w.thickness, above(0));
  r.finish();
}

void readObstacle(MapReader& r, ObstacleConfig& o, std::map<std::string, int>& names) {
  if (r.text("name", o.name)) checkUniqueName(r.diag(), names, o.name, r.get("name").Mark(), r.at("name"), "obstacle");
  readFootprint(r, o.footprint);
  r.vec2("position", o.position, Need::Required);
  r.number("yaw_deg", o.yaw, any(), Need::Optional, kDeg);
  r.finish();
}

void readBehaviour(MapReader& r, BehaviourConfig& b) {
  static const std::vector<std::string> kAllKeys = {"velocity", "points", "speed", "loop", "heading_noise_deg",
                                                    "start_after", "max_accel"};
  using B = BehaviourConfig::Type;
  std::string type;
  if (!r.choice<B>("type", b.type,
                   {{"constant_velocity", B::ConstantVelocity}, {"waypoints", B::Waypoints},
                    {"random_walk", B::RandomWalk}, {"bounce", B::Bounce}},
                   Need::Required, &type)) {
    r.allow(kAllKeys);
    r.finish();
    return;
  }
  r.variant(kAllKeys, "behaviour type '" + type + "'");
  switch (b.type) {
    case B::ConstantVelocity:
    case B::Bounce:
      r.vec2("velocity", b.velocity, Need::Required);
      break;
    case B::Waypoints: {
      const YAML::Node list = r.list("points", "points [x, y]", Need::Required);
      if (list.IsDefined() && withinLimit(r, list, "points", kMaxListItems)) {
        if (list.size() == 0) r.diag().error(list.Mark(), r.at("points"), "expected at least 1 point");
        forEach(list, r.at("points"), [&](const YAML::Node& item, const std::string& path, std::size_t) {
          Eigen::Vector2d q;
          if (readVec2(r.diag(), item, path, q)) b.waypoints.push_back(q);
        });
      }
      r.number("speed", b.speed, above(0));
      r.boolean("loop", b.loop);
      break;
    }
    case B::RandomWalk:
      r.number("speed", b.speed, atLeast(0));
      r.number("heading_noise_deg", b.heading_noise, atLeast(0), Need::Optional, kDeg);
      break;
  }
  if (b.type != B::Bounce) {
    r.number("start_after", b.start_after, atLeast(0));
    r.number("max_accel", b.max_accel, atLeast(0));
  }
  r.finish();
}

void readObject(MapReader& r, ObjectConfig& o, std::map<std::string, int>& names) {
  if (r.text("name", o.name, Need::Required)) {
    if (o.name.empty())
      r.diag().error(r.get("name").Mark(), r.at("name"), "must not be empty");
    else
      checkUniqueName(r.diag(), names, o.name, r.get("name").Mark(), r.at("name"), "object");
  }
  readFootprint(r, o.footprint);
  r.vec2("position", o.position, Need::Required);
  r.number("yaw_deg", o.yaw, any(), Need::Optional, kDeg);
  r.integer("features", o.feature_count, 0, Need::Optional, kMaxObjectFeatures);
  r.boolean("fixed_rotation", o.fixed_rotation);
  r.number("density", o.density, above(0));
  if (auto b = r.section("behaviour", Need::Required)) readBehaviour(*b, o.behaviour);
  r.finish();
}

/// Reads each map of the list under `key` with read(reader, item).
template <class T, class F>
void readList(MapReader& r, const std::string& key, const std::string& what, std::vector<T>& out, F read) {
  const YAML::Node list = r.list(key, what);
  if (!list.IsDefined() || !withinLimit(r, list, key, kMaxListItems)) return;
  forEach(list, r.at(key), [&](const YAML::Node& item, const std::string& path, std::size_t) {
    T value;
    if (auto m = MapReader::open(r.diag(), item, path)) read(*m, value);
    out.push_back(value);
  });
}

void readTarget(MapReader& r, TargetConfig& t) {
  const YAML::Node list = r.list("points", "target points", Need::Required);
  if (list.IsDefined() && withinLimit(r, list, "points", kMaxListItems)) {
    if (list.size() == 0) r.diag().error(list.Mark(), r.at("points"), "expected at least one point");
    forEach(list, r.at("points"), [&](const YAML::Node& item, const std::string& path, std::size_t) {
      Eigen::Vector3d p;
      if (readVec3(r.diag(), item, path, p)) t.points.push_back(p);
    });
  }
  r.number("sigma_mm", t.sigma, above(0), Need::Optional, 1e-3);
  r.finish();
}

void readWorld(MapReader& r, WorldConfig& w, CrossRefs& refs) {
  r.boolean("fixed_map", w.fixed_map);
  if (auto t = r.section("target")) readTarget(*t, w.target);
  readList(r, "points", "point sets", w.points, [&](MapReader& m, PointSetConfig& p) { readPointSet(m, p, refs); });
  std::map<std::string, int> wall_names, obstacle_names, object_names;
  readList(r, "walls", "walls", w.walls, [&](MapReader& m, WallConfig& x) { readWall(m, x, wall_names); });
  readList(r, "obstacles", "obstacles", w.obstacles,
           [&](MapReader& m, ObstacleConfig& x) { readObstacle(m, x, obstacle_names); });
  readList(r, "objects", "objects", w.objects, [&](MapReader& m, ObjectConfig& x) { readObject(m, x, object_names); });
  if (auto p = r.section("physics")) {
    p->integer("substeps", w.physics.substeps, 1, Need::Optional, kMaxPhysicsSteps);
    p->integer("velocity_iterations", w.physics.velocity_iterations, 1, Need::Optional, kMaxPhysicsSteps);
    p->integer("position_iterations", w.physics.position_iterations, 1, Need::Optional, kMaxPhysicsSteps);
    p->finish();
  }
  r.finish();
}

void readSensor(MapReader& r, SensorConfig& s) {
  using T = SensorConfig::Type;
  r.choice<T>("type", s.type, {{"projection", T::Projection}, {"image", T::Image}});
  r.number("margin_px", s.margin, atLeast(0));
  const bool min_ok = r.number("min_depth", s.min_depth, above(0));
  if (r.number("max_depth", s.max_depth, above(0)) && min_ok && !(s.max_depth > s.min_depth))
    r.diag().error(r.get("max_depth").Mark(), r.at("max_depth"),
                   "must be greater than min_depth (" + fmt(s.min_depth) + "), got " + fmt(s.max_depth));
  else if (min_ok && !r.has("max_depth") && !(s.max_depth > s.min_depth))
    r.diag().error(r.get("min_depth").Mark(), r.at("min_depth"),
                   "must be less than max_depth (" + fmt(s.max_depth) + "), got " + fmt(s.min_depth));
  r.boolean("occlusion", s.occlusion);
  r.number("pixel_sigma_px", s.pixel_sigma, atLeast(0));
  r.number("dropout", s.dropout, closed(0, 1));
  r.number("outlier_rate", s.outlier_rate, closed(0, 1));
  r.number("outlier_radius_px", s.outlier_radius, atLeast(0));
  if (r.has("frontend") || r.has("search_radius_px") || r.has("texels_per_m") || r.has("moving_cue") ||
      r.has("moving_mask")) {
    if (s.type != T::Image) {
      std::string key = "texels_per_m";
      for (const char* k : {"frontend", "search_radius_px", "moving_cue", "moving_mask"})
        if (r.has(k)) {
          key = k;
          break;
        }
      r.diag().error(r.keyMark(key), r.at(key), "is for sensor type 'image' only (type is 'projection')");
    }
  }
  if (auto st = r.section("stereo")) {
    if (s.type != T::Projection)
      r.diag().error(r.keyMark("stereo"), r.at("stereo"),
                     "is for sensor type 'projection' only (image mode renders one camera)");
    SensorConfig::Stereo stereo;
    st->number("baseline", stereo.baseline, above(0));
    st->number("min_disparity_px", stereo.min_disparity, atLeast(0));
    st->finish();
    s.stereo = stereo;
  }
  r.number("search_radius_px", s.search_radius, above(0));
  r.number("texels_per_m", s.texels_per_m, above(0));
  using C = SensorConfig::MovingCue;
  r.choice<C>("moving_cue", s.moving_cue, {{"geometric", C::Geometric}, {"mask", C::Mask}, {"both", C::Both}});
  if (auto m = r.section("moving_mask")) {
    s.moving_mask_given = true;
    slam::detection::MovingObjectMaskOptions& o = s.moving_mask;
    using L = slam::detection::Labelling;
    m->choice<L>("labelling", o.labelling, {{"gmm", L::kGmm}, {"icm", L::kIcm}, {"graphcut", L::kGraphCut}});
    m->number("smoothness", o.mrf.smoothness, atLeast(0));
    using P = slam::detection::Compensation;
    m->choice<P>("compensation", o.compensation, {{"none", P::kNone}, {"rotation", P::kRotation}, {"ground", P::kGround},
                                                          {"depth", P::kDepth}});
    m->choice<bool>("pose", s.mask_true_camera, {{"estimate", false}, {"true_camera", true}});
    m->number("new_reference_deg", o.new_reference_deg, above(0));
    m->number("new_reference_m", o.new_reference_m, above(0));
    m->integer("dilate_px", o.dilate_px, 0, Need::Optional, kMaxPatchPx);
    m->integer("score_from_frame", s.mask_score_from_frame, 0);
    m->integer("frames", s.mask_frames, 1, Need::Optional, kMaxSmallCount);
    m->integer("min_area_px", o.min_area_px, 0);
    m->integer("blur_px", o.blur_px, 0, Need::Optional, kMaxPatchPx);
    m->finish();
  }
  if (auto f = r.section("frontend")) {
    slam::FrontEndOptions& o = s.frontend;
    using M = slam::SearchMethod;
    f->choice<M>("method", o.method, {{"active", M::kActive}, {"klt", M::kKlt}});
    using D = slam::Detector;
    f->choice<D>("detector", o.detector, {{"shi_tomasi", D::kShiTomasi}, {"fast", D::kFast}, {"orb", D::kOrb}});
    f->integer("fast_threshold", o.fast_threshold, 1, Need::Optional, 255);
    f->integer("max_features", o.max_features, 1, Need::Optional, kMaxTrackers);
    f->integer("grid_cols", o.grid_cols, 1, Need::Optional, kMaxSmallCount);
    f->integer("grid_rows", o.grid_rows, 1, Need::Optional, kMaxSmallCount);
    f->integer("max_new_per_cell", o.max_new_per_cell, 1);
    f->number("quality_level", o.quality_level, exclusive(0, 1));
    f->number("min_distance_px", o.min_distance_px, atLeast(0));
    f->integer("patch_size", o.patch_size, 3, Need::Optional, kMaxPatchPx);
    if (o.patch_size % 2 == 0)
      f->diag().error(f->get("patch_size").Mark(), f->at("patch_size"), "must be odd, got " + std::to_string(o.patch_size));
    f->number("ncc_threshold", o.ncc_threshold, closed(-1, 1));
    f->number("gate_sigma", o.gate_sigma, above(0));
    f->number("max_search_radius_px", o.max_search_radius_px, above(0));
    f->boolean("warp_template", o.warp_template);
    f->integer("klt_window_px", o.klt_window_px, 3, Need::Optional, kMaxPatchPx);
    f->integer("klt_levels", o.klt_levels, 0, Need::Optional, kMaxPyramidLevels);
    f->finish();
    o.border_px = std::max(o.border_px, o.patch_size / 2 + 1);
  }
  r.finish();
}

void readImu(MapReader& r, ImuConfig& m) {
  r.integer("id", m.id, 0);
  r.number("rate_hz", m.rate_hz, {0.0, kMaxImuRateHz, true, false});
  using O = ImuConfig::Output;
  r.choice<O>("output", m.output, {{"inertial", O::Inertial}, {"velocity", O::Velocity}});
  r.number("velocity_noise_density", m.velocity_noise_density, atLeast(0));
  r.number("accel_noise_density", m.accel_noise_density, atLeast(0));
  r.number("gyro_noise_density", m.gyro_noise_density, atLeast(0));
  r.number("accel_random_walk", m.accel_random_walk, atLeast(0));
  r.number("gyro_random_walk", m.gyro_random_walk, atLeast(0));
  r.vec3("accel_bias", m.accel_bias);
  r.vec3("gyro_bias", m.gyro_bias);
  r.number("gravity", m.gravity, atLeast(0));
  if (auto mount = r.section("mount")) {
    mount->vec3("translation", m.t_ci);
    Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();
    if (mount->vec3("rotation_deg", rotation_deg)) m.R_ci = slam::so3Exp(rotation_deg * kDeg);
    mount->finish();
  }
  r.finish();
}

/// Where each sensor of the scenario was given, for the checks across the list.
struct SensorRefs {
  YAML::Mark sensor_mark;       ///< `sensor:` (when given)
  bool sensor_given = false;
  int cameras_in_list = 0;
  struct Ref {
    YAML::Mark mark;
    std::string path;
    int id = 0;
  };
  std::vector<Ref> ids;         ///< every sensor with its id, in file order
};

/// `sensors:`: a list of one-key maps, the key naming the kind (camera, imu) and its value
/// that sensor's section. A camera here has the keys of `sensor:` plus `id`.
void readSensors(MapReader& r, Scenario& s, SensorRefs& refs) {
  const YAML::Node list = r.list("sensors", "sensors ({camera: {...}} or {imu: {...}})");
  if (!list.IsDefined()) return;
  static const std::vector<std::string> kKinds = {"camera", "imu"};
  forEach(list, r.at("sensors"), [&](const YAML::Node& item, const std::string& path, std::size_t) {
    auto m = MapReader::open(r.diag(), item, path);
    if (!m) return;
    std::vector<std::string> given;
    for (const std::string& k : kKinds)
      if (m->has(k)) given.push_back(k);
    m->allow(kKinds);
    if (given.size() != 1) {
      // An entry of other keys gets "unknown key ...; valid keys: camera, imu" from finish().
      if (!given.empty() || item.size() == 0)
        r.diag().error(item.Mark(), path,
                       given.empty() ? "expected a sensor kind as the entry's key: " + joinList(kKinds)
                                     : "one sensor per entry; this one names " + joinList(given));
      m->finish();
      return;
    }
    const std::string& kind = given[0];
    auto sec = m->section(kind);
    m->finish();
    if (!sec) return;
    if (kind == "camera") {
      ++refs.cameras_in_list;
      if (refs.cameras_in_list > 1) {
        r.diag().error(item.Mark(), path,
                       "a second camera: the simulator renders one camera per run (sensors.camera may appear once)");
        return;
      }
      if (refs.sensor_given)
        r.diag().error(item.Mark(), path,
                       "the camera is given twice, here and in 'sensor' (line " + std::to_string(refs.sensor_mark.line + 1) +
                           "); keep one: a camera in 'sensors' replaces 'sensor'");
      SensorConfig c;
      sec->integer("id", c.id, 0);
      readSensor(*sec, c);
      s.sensor = c;
      refs.ids.push_back({item.Mark(), sec->at("id"), c.id});
    } else {
      ImuConfig imu;
      imu.id = static_cast<int>(s.imus.size()) + 1;
      readImu(*sec, imu);
      s.imus.push_back(imu);
      refs.ids.push_back({item.Mark(), sec->at("id"), imu.id});
    }
  });
}

/// Ids unique over all sensors; every IMU needs a camera trajectory defined between frames.
void checkSensors(Diagnostics& d, const Scenario& s, SensorRefs& refs, const YAML::Mark& sensors_mark) {
  if (!refs.cameras_in_list)
    refs.ids.insert(refs.ids.begin(), {refs.sensor_given ? refs.sensor_mark : YAML::Mark::null_mark(),
                                       refs.sensor_given ? "sensor" : "the camera", s.sensor.id});
  for (std::size_t i = 0; i < refs.ids.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (refs.ids[i].id == refs.ids[j].id) {
        d.error(refs.ids[i].mark, refs.ids[i].path,
                "sensor id " + std::to_string(refs.ids[i].id) + " is already used by " + refs.ids[j].path +
                    (refs.ids[j].mark.line >= 0 ? " (line " + std::to_string(refs.ids[j].mark.line + 1) + ")" : "") +
                    "; ids must be unique (the camera is 0 by default, IMUs 1, 2, ... in list order)");
        break;
      }
  if (!s.imus.empty() && s.camera.jitter.type == JitterConfig::Type::ProcessModel)
    d.error(sensors_mark, "sensors",
            "an IMU needs a camera motion with finite acceleration; camera.jitter type 'process_model' moves at "
            "constant velocity between frames and changes velocity by an impulse at each frame, so its "
            "acceleration is a train of impulses that an accelerometer cannot sample (use type 'sinusoids')");
  if (!s.imus.empty() && s.camera.trajectory.type == TrajectoryConfig::Type::Body)
    d.error(sensors_mark, "sensors",
            "an IMU needs a camera trajectory defined at every instant (static, linear, orbit or waypoints); a 'body' "
            "camera moves with a Box2D body stepped at the frame rate, so its motion between frames is not defined");
  for (std::size_t i = 0; i < s.imus.size(); ++i) {
    const double samples = std::floor(s.duration * s.imus[i].rate_hz) + 1.0;
    if (!(samples <= kMaxImuSamples))
      d.error(sensors_mark, "sensors",
              "IMU " + std::to_string(s.imus[i].id) + ": duration x rate_hz gives " + fmt(samples) + " samples; at most " +
                  fmt(kMaxImuSamples));
  }
}

/// A list of [x, y] points [m] under `key` (absent: `out` unchanged).
void readPoints2(MapReader& r, const std::string& key, const std::string& what, std::vector<Eigen::Vector2d>& out) {
  const YAML::Node list = r.list(key, what);
  if (!list.IsDefined() || !withinLimit(r, list, key, kMaxListItems)) return;
  out.clear();
  forEach(list, r.at(key), [&](const YAML::Node& item, const std::string& path, std::size_t) {
    double xy[2];
    if (readNumbers(r.diag(), item, path, xy, 2)) out.emplace_back(xy[0], xy[1]);
  });
}

/// The planar robot (`robot:`; docs/planar-slam.md, section 15): its course generator and the
/// generator's settings, each key with its unit.
void readRobot(MapReader& r, PlanarConfig& p) {
  static const std::vector<std::string> kAllKeys = {
      "speed", "turn_rate_deg", "dt", "landmarks", "landmark_clearance", "landmark_spread", "min_range", "max_range",
      "sigma_speed_fraction", "sigma_turn_rate_deg", "sigma_range", "sigma_bearing_deg", "max_steer_deg",
      "max_steer_rate_deg", "wheelbase", "observe_every", "at_waypoint", "loops", "sigma_speed", "sigma_steer_deg",
      "unbiased_increment", "waypoints", "odometry_id", "range_bearing_id", "truth", "radius", "substeps", "walls",
      "obstacles", "objects", "objects_collide", "sensor", "driver", "pursuit"};
  using C = PlanarConfig::Course;
  std::string course;
  if (!r.choice<C>("course", p.course, {{"huang_circle", C::HuangCircle}, {"bailey_loop", C::BaileyLoop}},
                   Need::Required, &course)) {
    r.allow(kAllKeys);
    r.finish();
    return;
  }
  r.variant(kAllKeys, "course '" + course + "'");
  r.integer("odometry_id", p.odometry_id, 0, Need::Optional, kMaxSmallCount);
  r.integer("range_bearing_id", p.range_bearing_id, 0, Need::Optional, kMaxSmallCount);
  if (p.odometry_id == p.range_bearing_id && r.has("odometry_id"))
    r.diag().error(r.get("odometry_id").Mark(), r.at("odometry_id"), "must differ from range_bearing_id");
  std::string truth = "generator";
  if (r.text("truth", truth)) {
    if (truth != "generator" && truth != "box2d")
      r.diag().error(r.get("truth").Mark(), r.at("truth"), "expected one of generator, box2d; got '" + truth + "'");
    p.box2d = truth == "box2d";
  }
  for (const char* k : {"radius", "substeps", "walls", "obstacles", "objects", "objects_collide", "sensor"})
    if (!p.box2d && r.has(k))
      r.diag().error(r.keyMark(k), r.at(k), "is used with truth: box2d only (the robot as a Box2D body)");
  r.number("radius", p.radius, above(0));
  r.integer("substeps", p.substeps, 1, Need::Optional, kMaxSmallCount);
  std::map<std::string, int> names;
  readList(r, "walls", "walls", p.walls, [&](MapReader& w, WallConfig& c) { readWall(w, c, names); });
  readList(r, "obstacles", "obstacles", p.obstacles, [&](MapReader& o, ObstacleConfig& c) { readObstacle(o, c, names); });
  std::map<std::string, int> object_names;
  readList(r, "objects", "objects", p.objects, [&](MapReader& o, ObjectConfig& c) {
    if (o.has("features"))
      o.diag().error(o.keyMark("features"), o.at("features"),
                     "robot objects carry no feature points (the robot's sensor sees the landmark poles)");
    readObject(o, c, object_names);
    c.feature_count = 0;
  });
  r.boolean("objects_collide", p.objects_collide);
  if (auto sn = r.section("sensor")) {
    PlanarConfig::Sensor& c = p.sensor.emplace();
    sn->number("min_range", c.min_range, above(0));
    sn->number("max_range", c.max_range, above(0));
    if (!(c.max_range > c.min_range))
      sn->diag().error(sn->has("max_range") ? sn->get("max_range").Mark() : sn->mark(), sn->at("max_range"),
                       "expected above min_range (" + fmt(c.min_range) + " m)");
    sn->number("fov_deg", c.fov, Range{0, 360, true, false}, Need::Optional, kDeg);
    sn->number("sigma_range", c.sigma_range, above(0));
    sn->number("sigma_bearing_deg", c.sigma_bearing, above(0), Need::Optional, kDeg);
    sn->number("dropout", c.dropout, Range{0, 1, false, true});
    sn->number("clutter_per_scan", c.clutter, closed(0, 100));
    sn->boolean("occlusion", c.occlusion);
    sn->number("pole_radius", c.pole_radius, above(0));
    sn->finish();
  }
  if (p.course == C::HuangCircle) {
    slam::HuangCircleConfig& c = p.huang;
    r.number("speed", c.v, above(0));
    r.number("turn_rate_deg", c.w, any(), Need::Optional, kDeg);
    if (!(c.w != 0.0)) r.diag().error(r.get("turn_rate_deg").Mark(), r.at("turn_rate_deg"), "expected a non-zero turn rate (the robot drives circles)");
    r.number("dt", c.dt, above(0));
    r.integer("landmarks", c.landmarks, 1, Need::Optional, kMaxLandmarks);
    r.number("landmark_clearance", c.landmark_clearance, atLeast(0));
    r.number("landmark_spread", c.landmark_spread, atLeast(0));
    if (c.w != 0.0 && !(c.landmark_spread >= c.landmark_clearance && c.landmark_spread < std::abs(c.v / c.w)))
      r.diag().error(r.has("landmark_spread") ? r.get("landmark_spread").Mark() : r.mark(), r.at("landmark_spread"),
                     "expected in [landmark_clearance, circle radius speed / turn rate) = [" + fmt(c.landmark_clearance) +
                         ", " + fmt(std::abs(c.v / c.w)) + ") m");
    r.number("min_range", c.min_range, above(0));
    r.number("max_range", c.max_range, above(0));
    if (!(c.max_range > c.min_range))
      r.diag().error(r.has("max_range") ? r.get("max_range").Mark() : r.mark(), r.at("max_range"),
                     "expected above min_range (" + fmt(c.min_range) + " m)");
    r.number("sigma_speed_fraction", c.sigma_v_fraction, above(0));
    r.number("sigma_turn_rate_deg", c.sigma_w, above(0), Need::Optional, kDeg);
    r.number("sigma_range", c.sigma_range, above(0));
    r.number("sigma_bearing_deg", c.sigma_bearing, above(0), Need::Optional, kDeg);
  } else {
    slam::BaileyLoopConfig& c = p.bailey;
    r.number("speed", c.speed, above(0));
    r.number("max_steer_deg", c.max_steer, exclusive(0, 90), Need::Optional, kDeg);
    r.number("max_steer_rate_deg", c.max_steer_rate, above(0), Need::Optional, kDeg);
    r.number("wheelbase", c.wheelbase, above(0));
    r.number("dt", c.dt, above(0));
    r.integer("observe_every", c.observe_every, 1, Need::Optional, kMaxSmallCount);
    r.number("at_waypoint", c.at_waypoint, above(0));
    r.integer("loops", c.loops, 1, Need::Optional, kMaxSmallCount);
    r.number("sigma_speed", c.sigma_v, above(0));
    r.number("sigma_steer_deg", c.sigma_steer, above(0), Need::Optional, kDeg);
    r.number("max_range", c.max_range, above(0));
    r.number("sigma_range", c.sigma_range, above(0));
    r.number("sigma_bearing_deg", c.sigma_bearing, above(0), Need::Optional, kDeg);
    r.boolean("unbiased_increment", c.unbiased_increment);
    using D = PlanarConfig::Driver;
    r.choice<D>("driver", p.driver, {{"waypoints", D::Waypoints}, {"pure_pursuit", D::PurePursuit}});
    p.pursuit.max_speed = c.speed;  // the course speed unless robot.pursuit says otherwise
    if (auto pp = r.section("pursuit")) {
      if (p.driver != D::PurePursuit)
        pp->diag().error(r.keyMark("pursuit"), r.at("pursuit"), "is used with driver: pure_pursuit only");
      pp->number("lookahead", p.pursuit.lookahead, above(0));
      pp->number("max_speed", p.pursuit.max_speed, above(0));
      pp->number("min_speed", p.pursuit.min_speed, above(0));
      pp->number("max_lateral_acc", p.pursuit.max_lateral_acc, above(0));
      pp->number("search_window", p.pursuit.search_window, above(0));
      if (!(p.pursuit.max_speed >= p.pursuit.min_speed))
        pp->diag().error(pp->mark(), pp->at("max_speed"),
                         "expected at least min_speed (" + fmt(p.pursuit.min_speed) + " m/s)");
      pp->finish();
    }
    readPoints2(r, "waypoints", "waypoints [x, y]", c.waypoints);
    if (r.has("waypoints") && c.waypoints.size() < 2)
      r.diag().error(r.get("waypoints").Mark(), r.at("waypoints"), "expected at least 2 waypoints [x, y]");
    readPoints2(r, "landmarks", "landmarks [x, y]", c.landmarks);
  }
  r.finish();
}

void readEstimator(MapReader& r, EstimatorConfig& e) {
  using T = EstimatorConfig::Type;
  r.choice<T>("type", e.type,
              {{"monoslam", T::MonoSlam}, {"monoslambot", T::MonoSlamBot}, {"oracle", T::Oracle}, {"bot", T::Bot},
               {"dead_reckoning", T::DeadReckoning}, {"vislam", T::Vislam}, {"ekf_slam", T::EkfSlam},
               {"ideal_ekf", T::IdealEkf}, {"fej_ekf", T::FejEkf}, {"oc_ekf", T::OcEkf},
               {"robocentric_ekf", T::RobocentricEkf}, {"fastslam", T::FastSlam}});
  if (auto f = r.section("fastslam")) {
    f->integer("particles", e.fastslam.particles, 1, Need::Optional, 1000000);
    f->number("resample_threshold", e.fastslam.resample_threshold, Range{0, 1, true, false});
    f->finish();
  }
  r.number("observability_from_s", e.observability_from, atLeast(0));
  {
    // estimator.association: `known` for every estimator (the measurements' ids); the planar
    // EKF-SLAM types also take `nn`, `jcbb` or a map {method, gate_probability, ...}.
    const bool planar_ekf = e.type == T::EkfSlam || e.type == T::FejEkf || e.type == T::OcEkf;
    const YAML::Node an = r.get("association");
    slam::AssociationOptions& o = e.association;
    using M = slam::AssociationMethod;
    const std::vector<std::pair<std::string, M>> words = {
        {"known", M::Known}, {"nn", M::NearestNeighbour}, {"jcbb", M::Jcbb}};
    auto method = [&](const YAML::Node& n, const std::string& path) {
      if (n.IsScalar())
        for (const auto& w : words)
          if (w.first == n.Scalar()) {
            o.method = w.second;
            if (w.second != M::Known && !planar_ekf)
              r.diag().error(n.Mark(), path,
                             "'" + w.first + "' association is for the planar EKF-SLAM types ekf_slam, fej_ekf and "
                             "oc_ekf (ideal_ekf linearises at the true landmarks by id; robocentric_ekf and "
                             "fastslam take known ids only; camera estimators associate by the measurements' "
                             "ids: the projection sensor's or the image front end's)");
            return;
          }
      r.diag().error(n.Mark(), path,
                     std::string("expected ") + (planar_ekf ? "one of known, nn, jcbb" : "'known'") + "; got " +
                         describe(n));
    };
    if (an.IsMap()) {
      MapReader a(r.diag(), an, r.at("association"));
      const YAML::Node m = a.get("method", Need::Required);
      if (m.IsDefined()) method(m, a.at("method"));
      a.number("gate_probability", o.gate_probability, exclusive(0, 1));
      a.number("joint_probability", o.joint_probability, exclusive(0, 1));
      int nodes = static_cast<int>(o.max_nodes);
      if (a.integer("max_nodes", nodes, 1, Need::Optional, 100000000)) o.max_nodes = nodes;
      a.integer("confirm_hits", o.confirm_hits, 1, Need::Optional, 1000);
      a.integer("confirm_scans", o.confirm_scans, 1, Need::Optional, 100000);
      a.finish();
    } else if (an.IsDefined()) {
      method(an, r.at("association"));
    }
  }
  if (auto v = r.section("vislam")) {
    slam::VislamOptions& o = e.vislam;
    using M = slam::VislamMode;
    v->choice<M>("mode", o.mode,
                 {{"slam", M::Slam}, {"localize", M::Localize}, {"map", M::Map}, {"dead_reckoning", M::DeadReckoning}});
    v->integer("max_landmarks", o.max_landmarks, 1, Need::Optional, kMaxLandmarks);
    v->integer("drop_after_frames", o.drop_after_frames, 1);
    Eigen::Vector2d grid;
    if (v->vec2("grid", grid)) {
      if (!(grid[0] >= 1 && grid[1] >= 1 && grid[0] <= kMaxSmallCount && grid[1] <= kMaxSmallCount) ||
          grid[0] != std::floor(grid[0]) || grid[1] != std::floor(grid[1]))
        v->diag().error(v->get("grid").Mark(), v->at("grid"),
                        "expected [columns, rows], whole numbers in [1, " + std::to_string(kMaxSmallCount) + "]");
      else
        o.grid_cols = static_cast<int>(grid[0]), o.grid_rows = static_cast<int>(grid[1]);
    }
    v->number("gate_alpha", o.gate_alpha, Range{0, 1, true, false});
    v->number("max_depth", o.max_depth, above(0));
    v->number("max_vertical_px", o.max_vertical_px, above(0));
    v->boolean("first_estimate_jacobians", o.first_estimate_jacobians);
    v->integer("update_iterations", o.update_iterations, 1, Need::Optional, 50);
    using L = slam::VislamLandmarks;
    v->choice<L>("landmarks", o.landmarks, {{"xyz", L::Xyz}, {"anchored_inverse_depth", L::AnchoredInverseDepth}});
    using TI = slam::VislamTwistIntegration;
    v->choice<TI>("twist_integration", o.twist_integration, {{"hold", TI::Hold}, {"trapezoid", TI::Trapezoid}});
    using F = slam::VislamErrorForm;
    v->choice<F>("error_form", o.error_form, {{"body", F::Body}, {"invariant", F::Invariant}});
    if (o.landmarks == slam::VislamLandmarks::AnchoredInverseDepth && o.error_form == F::Body) {
      const std::string key = v->get("landmarks") ? "landmarks" : "error_form";
      v->diag().error(v->get(key).Mark(), v->at(key),
                      "landmarks anchored_inverse_depth needs error_form invariant (set landmarks: xyz for the body form)");
    }
    if (auto w = v->section("process_noise")) {
      double lin = 0.0, ang = 0.0;
      const bool l = w->number("linear_velocity_density", lin, atLeast(0), Need::Required);
      const bool a = w->number("angular_velocity_density", ang, atLeast(0), Need::Required);
      if (l && a) {
        slam::Vec6 d;
        d << slam::Vec3::Constant(lin * lin), slam::Vec3::Constant(ang * ang);
        o.W = d.asDiagonal();
        e.vislam_W_given = true;
      }
      w->finish();
    }
    v->finish();
  }
  if (auto lm = r.section("local_maps")) {
    if (e.type != T::MonoSlam)
      lm->diag().error(r.get("local_maps").Mark(), r.at("local_maps"),
                       "local maps are for estimator type 'monoslam' (every feature mapped); MonoSLAMBOT's "
                       "classification does not gate them yet");
    slam::LocalMapsOptions o;
    using M = slam::LocalMapsOptions::Method;
    lm->choice<M>("method", o.method, {{"joined", M::Joined}, {"base_frames", M::BaseFrames}}, Need::Required);
    lm->integer("max_features", o.max_features, 4, Need::Required, kMaxLandmarks);
    lm->number("fuse_gate_probability", o.fuse_gate_probability, exclusive(0, 1));
    lm->finish();
    e.local_maps = o;
  }
  if (auto dr = r.section("dead_reckoning")) {
    dr->integer("target_frames", e.dead_reckoning_target_frames, 0);
    dr->finish();
  }
  slam::MonoSlamOptions& o = e.monoslam;
  using K = slam::LandmarkKind;
  std::string landmark_word;
  // particle_xyz: XYZ map features, started by Davison's delayed particle initialisation.
  if (r.choice<K>("landmark", o.landmark,
                  {{"inverse_scaling", K::InverseScaling}, {"inverse_depth", K::InverseDepth}, {"xyz", K::Xyz},
                   {"particle_xyz", K::Xyz}},
                  Need::Optional, &landmark_word))
    o.particle_depth_init = landmark_word == "particle_xyz";
  if (auto p = r.section("particle")) {
    slam::ParticleDepthOptions& po = o.particle;
    p->integer("count", po.particles, 1, Need::Optional, kMaxSmallCount);
    p->number("min_depth", po.min_depth, above(0));
    p->number("max_depth", po.max_depth, above(0));
    p->number("prune_probability", po.prune_probability, exclusive(0, 1));
    p->number("convert_ratio", po.convert_ratio, above(0));
    p->integer("max_failed_matches", po.max_failed_matches, 1);
    p->integer("max_attempts", po.max_attempts, 0);
    if (!(po.max_depth > po.min_depth))
      p->diag().error(p->has("max_depth") ? p->get("max_depth").Mark() : p->mark(), p->at("max_depth"),
                      "expected max_depth > min_depth (" + fmt(po.min_depth) + " m), got " + fmt(po.max_depth) + " m");
    p->finish();
  }
  if (auto p = r.section("prior")) {
    p->number("inverse_depth_mean", o.prior.inverse_depth_mean, above(0));
    p->number("inverse_depth_sigma", o.prior.inverse_depth_sigma, above(0));
    p->number("depth_mean", o.prior.depth_mean, above(0));
    p->number("depth_sigma", o.prior.depth_sigma, above(0));
    p->finish();
  }
  if (auto p = r.section("process_noise")) {
    p->number("linear_acc", o.process.sigma_linear_acc, above(0));
    p->number("angular_acc", o.process.sigma_angular_acc, above(0));
    p->finish();
  }
  r.number("gate_probability", o.gate_probability, exclusive(0, 1));
  using U = slam::MonoSlamOptions::UpdateMethod;
  r.choice<U>("update", o.update_method, {{"gating", U::Gating}, {"one_point_ransac", U::OnePointRansac}});
  if (auto p = r.section("ransac")) {
    p->number("inlier_threshold_px", o.ransac.inlier_threshold, above(0));
    p->number("probability", o.ransac.probability, exclusive(0, 1));
    p->integer("max_hypotheses", o.ransac.max_hypotheses, 1, Need::Optional, kMaxSmallCount);
    p->number("rescue_probability", o.ransac.rescue_probability, exclusive(0, 1));
    p->finish();
  }
  r.integer("max_landmarks", o.max_landmarks, 1, Need::Optional, kMaxLandmarks);
  r.integer("min_matched", o.min_matched, 0);
  r.integer("max_new_per_frame", o.max_new_per_frame, 0);
  r.integer("target_visible", o.target_visible, 0, Need::Optional, kMaxLandmarks);
  r.integer("forget_after_frames", o.forget_after_frames, 0);
  r.integer("reinit_after_frames", o.reinit_after_frames, 0);
  if (const YAML::Node g = r.get("grid"); g.IsDefined()) {
    double cr[2];
    if (readNumbers(r.diag(), g, r.at("grid"), cr, 2)) {
      if (cr[0] < 1 || cr[1] < 1 || cr[0] != std::floor(cr[0]) || cr[1] != std::floor(cr[1]))
        r.diag().error(g.Mark(), r.at("grid"), "expected two integers >= 1 (columns, rows)");
      else if (cr[0] > kMaxSmallCount || cr[1] > kMaxSmallCount)
        r.diag().error(g.Mark(), r.at("grid"),
                       "columns and rows must be at most " + std::to_string(kMaxSmallCount) +
                           " (slambot's limit for this size, docs/scenario-format.md \"Limits\")");
      else
        o.grid_cols = static_cast<int>(cr[0]), o.grid_rows = static_cast<int>(cr[1]);
    }
  }
  r.number("image_margin_px", o.image_margin_px, atLeast(0));
  r.integer("judge_after", o.judge_after, 1);
  r.number("min_match_ratio", o.min_match_ratio, closed(0, 1));
  r.number("linearity_threshold", o.linearity_threshold, above(0));
  r.boolean("anchored", o.anchor_inverse_scaling);
  r.number("converged_ratio", o.converged_ratio, above(0));
  r.integer("full_psd_check_every", o.full_psd_check_every, 0);
  if (auto h = r.section("health")) {
    h->integer("window", o.health.window, 0);
    h->number("nis_alpha", o.health.alpha, exclusive(0, 1));
    h->number("max_gated_fraction", o.health.max_gated_fraction, Range{0, 1, true, false});
    h->integer("min_measured", o.health.min_measured, 1);
    h->finish();
  }
  if (auto c = r.section("classifier")) {
    if (e.type == T::Bot)
      c->diag().error(r.get("classifier").Mark(), r.at("classifier"),
                      "estimator type 'bot' runs no SLAM and classifies nothing (the section is for 'monoslambot'; "
                      "'monoslam' and 'oracle' keep it unused, so that a file can switch with --set estimator.type)");
    slam::ClassifierOptions& co = e.monoslambot.classifier;
    using M = slam::ClassifierOptions::Method;
    c->choice<M>("method", co.method, {{"ray_bundle", M::RayBundle}, {"epipolar", M::Epipolar}});
    c->number("alpha", co.alpha, exclusive(0, 1));
    c->number("min_parallax_deg", co.min_parallax_deg, above(0));
    c->integer("rays", co.rays, 3, Need::Optional, kMaxSmallCount);
    c->number("min_baseline", co.min_baseline, atLeast(0));
    c->integer("max_frames", co.max_frames, 1, Need::Optional, kMaxSmallCount);
    c->number("max_condition", co.max_condition, above(1));
    c->boolean("reopen_on_parallax", co.reopen_on_parallax);
    c->integer("reopen_after_frames", co.reopen_after_frames, 0);
    c->boolean("retest", e.monoslambot.retest_inconsistent);
    c->boolean("correlated", e.monoslambot.correlated_rays);
    c->number("keyframe_baseline", e.monoslambot.keyframe_baseline, above(0));
    c->integer("max_keyframes", e.monoslambot.max_keyframes, 3, Need::Optional, kMaxSmallCount);
    int window = 0;
    if (c->integer("consistency_window", window, 1, Need::Optional, kMaxSmallCount)) e.consistency_window = window;
    c->number("consistency_probability", o.consistency_probability, exclusive(0, 1));
    using CS = slam::MonoSlamOptions::ConsistencyStatistic;
    c->choice<CS>("consistency_statistic", o.consistency_statistic,
                  {{"mean_innovation", CS::MeanInnovation}, {"chi_square_sum", CS::ChiSquareSum}});
    c->finish();
  }
  if (auto t = r.section("trackers")) {
    using EM = TrackerConfig::EgoMotion;
    using I = TrackerConfig::Init;
    TrackerConfig& tc = e.trackers;
    bool enabled = false;
    if (t->boolean("enabled", enabled)) {
      tc.enabled = enabled;
      if (e.type != T::MonoSlam && !enabled)
        t->diag().error(t->get("enabled").Mark(), t->at("enabled"),
                        "estimator types 'bot', 'monoslambot' and 'oracle' track moving features: trackers cannot be disabled");
      if (e.type == T::MonoSlam && enabled)
        t->diag().error(t->get("enabled").Mark(), t->at("enabled"),
                        "estimator type 'monoslam' maps every feature and tracks none: to track moving features "
                        "use type 'oracle' (by the truth labels) or 'monoslambot' (by the classifier)");
    }
    EM ego = EM::SlamCamera;
    if (t->choice<EM>("ego_motion", ego, {{"known_camera", EM::KnownCamera}, {"slam_camera", EM::SlamCamera}})) {
      tc.ego_motion = ego;
      if (e.type == T::Bot && ego == EM::SlamCamera)
        t->diag().error(t->get("ego_motion").Mark(), t->at("ego_motion"),
                        "estimator type 'bot' runs no SLAM: expected 'known_camera' (use type 'oracle' or 'monoslambot' for 'slam_camera')");
    }
    t->choice<I>("init", tc.init, {{"prior", I::Prior}, {"truth_sampled", I::TruthSampled}});
    slam::BotOptions& b = tc.bank.bot;
    if (auto p = t->section("prior")) {
      p->number("inverse_depth_mean", b.inverse_depth_mean, above(0));
      p->number("inverse_depth_sigma", b.inverse_depth_sigma, above(0));
      p->number("sigma_velocity", b.sigma_velocity, above(0));
      p->finish();
    }
    t->number("sigma_acc", b.sigma_acc, above(0));
    t->number("sigma_acc_vertical", b.sigma_acc_vertical, above(0));
    // Motion modes of an IMM tracker (docs/bot.md, section 16): at least two.
    const YAML::Node modes = t->list("modes", "modes {sigma_acc, sigma_acc_vertical, sojourn_s}");
    if (modes.IsDefined() && withinLimit(*t, modes, "modes", kMaxListItems)) {
      if (modes.size() < 2)
        t->diag().error(modes.Mark(), t->at("modes"),
                        "expected at least 2 motion modes (one mode is sigma_acc and sigma_acc_vertical), got " +
                            std::to_string(modes.size()));
      if (t->get("sigma_acc").IsDefined() || t->get("sigma_acc_vertical").IsDefined())
        t->diag().error(modes.Mark(), t->at("modes"),
                        "give either 'modes' or 'sigma_acc'/'sigma_acc_vertical': the modes replace the single model");
      forEach(modes, t->at("modes"), [&](const YAML::Node& item, const std::string& path, std::size_t) {
        auto m = MapReader::open(t->diag(), item, path);
        if (!m) return;
        slam::BotMotionMode md;
        m->number("sigma_acc", md.sigma_acc, above(0), Need::Required);
        m->number("sigma_acc_vertical", md.sigma_acc_vertical, above(0), Need::Required);
        m->number("sojourn_s", md.sojourn, above(0), Need::Required);
        m->finish();
        b.modes.push_back(md);
      });
    }
    t->number("gate_probability", b.gate_probability, exclusive(0, 1));
    t->integer("max_trackers", tc.bank.max_trackers, 1, Need::Optional, kMaxTrackers);
    t->integer("delete_after_misses", tc.bank.delete_after_misses, 1);
    t->finish();
  }
  if (auto p = r.section("initial")) {
    p->number("sigma_position_mm", e.init_sigma_position, above(0), Need::Optional, 1e-3);
    p->number("sigma_orientation_deg", e.init_sigma_orientation, above(0), Need::Optional, kDeg);
    p->number("sigma_velocity", e.init_sigma_velocity, above(0));
    p->number("sigma_angular_velocity_deg", e.init_sigma_angular_velocity, above(0), Need::Optional, kDeg);
    p->finish();
  }
  r.finish();
}

/// Static points and object features together stay below the image front end's track ids.
void checkPointTotal(MapReader& r, const WorldConfig& w) {
  long long total = static_cast<long long>(w.target.points.size());
  for (const PointSetConfig& p : w.points)
    total += p.where == PointSetConfig::Where::Explicit ? static_cast<long long>(p.points.size()) : p.count;
  for (const ObjectConfig& o : w.objects) total += o.feature_count;
  if (total > kMaxFeaturePoints)
    r.diag().error(r.mark(), r.path(),
                   "has " + std::to_string(total) + " feature points (target, point sets and object features); at most " +
                       std::to_string(kMaxFeaturePoints) + " (slambot's limit, docs/scenario-format.md \"Limits\")");
}

void checkCrossRefs(Diagnostics& d, const WorldConfig& w, const CrossRefs& refs) {
  if (refs.trajectory_body) {
    std::vector<std::string> names;
    for (const auto& o : w.objects) names.push_back(o.name);
    if (std::find(names.begin(), names.end(), refs.trajectory_body->value) == names.end()) {
      std::string msg = "'" + refs.trajectory_body->value + "' does not name an object in world.objects";
      const std::string guess = closest(refs.trajectory_body->value, names);
      if (!guess.empty())
        msg += "; did you mean '" + guess + "'?";
      else
        msg += names.empty() ? " (there are none)" : "; objects: " + joinList(names);
      d.error(refs.trajectory_body->mark, refs.trajectory_body->path, msg);
    }
  }
  if (w.walls.empty())
    for (const auto& ref : refs.points_on_walls)
      d.error(ref.mark, ref.path, "points of type 'walls' need at least one wall in world.walls");
  if (w.obstacles.empty())
    for (const auto& ref : refs.points_on_obstacles)
      d.error(ref.mark, ref.path, "points of type 'obstacles' need at least one obstacle in world.obstacles");
}

}  // namespace

Scenario readScenario(Diagnostics& d, const YAML::Node& root, const std::string& label) {
  Scenario s;
  s.source_path = label;
  // The default name goes into JSON outputs: a file name that is not UTF-8 is escaped.
  s.name = escapeInvalidUtf8(std::filesystem::path(label).stem().string());
  auto r = MapReader::open(d, root, "");
  if (!r) return s;
  r->text("name", s.name);
  r->text("description", s.description);
  r->number("duration", s.duration, above(0), Need::Required);
  if (const YAML::Node n = r->get("seed"); n.IsDefined()) {
    // Seeds up to 2^63 - 1; larger ones are not useful enough to need unsigned parsing.
    long long v = 0;
    if (readInteger(d, n, r->at("seed"), v, 0, std::numeric_limits<long long>::max())) s.seed = static_cast<std::uint64_t>(v);
  }
  CrossRefs refs;
  // A planar robot scenario (`robot:`) has no camera and no world: section; its Box2D world is
  // the robot's own (robot.walls, obstacles, objects).
  if (auto rb = r->section("robot")) {
    s.planar.emplace();
    readRobot(*rb, *s.planar);
    // Both courses start at the origin (slam/planar: HuangCircleRun, BaileyLoopRun).
    if (d.empty()) checkRobotGeometry(*rb, *s.planar, Eigen::Vector2d::Zero());
    for (const char* k : {"camera", "world", "sensor", "sensors"})
      if (r->has(k))
        d.error(r->keyMark(k), k,
                "not used by a planar robot scenario (robot:): its course generator gives the truth, the odometry "
                "and the range-bearing returns");
    if (!r->section("estimator") || !r->section("estimator")->has("type"))
      d.error(r->keyMark("robot"), "estimator.type",
              "a planar robot scenario needs estimator.type: one of ekf_slam, ideal_ekf, fej_ekf, oc_ekf, "
              "robocentric_ekf, fastslam");
    else if (auto es = r->section("estimator")) readEstimator(*es, s.estimator);
    if (d.empty() && !isPlanarEstimator(s.estimator.type))
      d.error(r->section("estimator")->get("type").Mark(), "estimator.type",
              "'" + std::string(estimatorTypeName(s.estimator.type)) +
                  "' needs a camera; a planar robot scenario takes ekf_slam, ideal_ekf, fej_ekf, oc_ekf, robocentric_ekf "
                  "or fastslam");
    const double dt = s.planar->course == PlanarConfig::Course::HuangCircle
                          ? s.planar->huang.dt
                          : s.planar->bailey.dt * s.planar->bailey.observe_every;
    if (d.empty() && s.duration < dt)
      d.error(r->get("duration").Mark(), "duration", "expected at least one scan interval (" + fmt(dt) + " s)");
    if (d.empty() && !(s.duration / dt <= kMaxFrames))
      d.error(r->get("duration").Mark(), "duration", "gives more than " + fmt(kMaxFrames) + " scans");
    if (d.empty() && s.planar->course == PlanarConfig::Course::BaileyLoop) {
      // The truth's commands and the drive's figures (robot.driver): pure pursuit's commands
      // replace Bailey's steering; either way the lap time and cross-track error are measured.
      PlanarConfig& p = *s.planar;
      try {
        if (p.driver == PlanarConfig::Driver::PurePursuit) {
          p.drive = purePursuitCourse(p.bailey, p.pursuit);
          p.bailey.commands = std::move(p.drive.commands);
        }
        const slam::BaileyLoopRun run(p.bailey, s.seed, 0);
        if (p.driver == PlanarConfig::Driver::Waypoints) {
          std::vector<slam::Vec2> u;
          for (int k = 0; k < run.steps(); ++k) u.push_back(run.command(k));
          p.drive = scoreCourse(p.bailey, u);
        }
        p.drive.commands.clear();
      } catch (const std::exception& e) {
        d.error(r->keyMark("robot"), "robot", std::string("the loop cannot be driven: ") + e.what());
      }
    }
    for (const char* k : {"name", "description", "duration", "seed", "robot", "estimator", "camera", "world", "sensor",
                          "sensors"})
      r->allow({k});
    r->finish();
    return s;
  }
  if (auto c = r->section("camera", Need::Required)) readCamera(*c, s.camera, refs);
  // Frame indices are ints and every frame a line of several files: the run must fit.
  const double frames = std::floor(s.duration * s.camera.frame_rate) + 1.0;
  if (!(frames <= kMaxFrames))
    d.error(r->get("duration").Mark(), "duration",
            "duration x camera.frame_rate gives " + fmt(frames) + " frames; at most " + fmt(kMaxFrames) +
                " (about 92 hours at 30 Hz)");
  if (auto w = r->section("world", Need::Required)) {
    readWorld(*w, s.world, refs);
    checkPointTotal(*w, s.world);
  }
  SensorRefs sensor_refs;
  if (auto sn = r->section("sensor")) {
    sensor_refs.sensor_given = true;
    sensor_refs.sensor_mark = r->keyMark("sensor");
    readSensor(*sn, s.sensor);
  }
  readSensors(*r, s, sensor_refs);
  checkSensors(d, s, sensor_refs, r->keyMark("sensors"));
  if (auto es = r->section("estimator")) readEstimator(*es, s.estimator);
  if (isPlanarEstimator(s.estimator.type))
    d.error(r->section("estimator")->get("type").Mark(), "estimator.type",
            "'" + std::string(estimatorTypeName(s.estimator.type)) +
                "' is a planar robot's filter: the scenario needs a robot: section (scenarios/huang_circles.yaml)");
  if (s.sensor.type == SensorConfig::Type::Image && s.estimator.type == EstimatorConfig::Type::Bot)
    d.error(r->get("sensor").Mark(), "sensor.type",
            "'image' needs an estimator with SLAM ('monoslam', 'monoslambot' or 'oracle'); 'bot' runs on the known "
            "camera with the projection sensor's ids");
  if (s.sensor.type == SensorConfig::Type::Image && s.sensor.moving_cue != SensorConfig::MovingCue::Geometric) {
    using ET = EstimatorConfig::Type;
    const bool both = s.sensor.moving_cue == SensorConfig::MovingCue::Both;
    const ET want = both ? ET::MonoSlamBot : ET::MonoSlam;
    if (s.estimator.type != want || s.estimator.local_maps)
      d.error(r->section("sensor")->get("moving_cue").Mark(), "sensor.moving_cue",
              both ? std::string("'both' puts the mask in front of MONOSLAMBOT's classifier: it needs estimator.type "
                                 "'monoslambot', got '") + estimatorTypeName(s.estimator.type) + "'"
                   : std::string("'mask' is the mask alone in front of MonoSLAM: it needs estimator.type 'monoslam' "
                                 "in one map (for the mask with the classifier, 'both'), got '") +
                         estimatorTypeName(s.estimator.type) + (s.estimator.local_maps ? "' with local_maps" : "'"));
  }
  r->finish();
  checkCrossRefs(d, s.world, refs);
  if (d.empty())
    if (auto w = r->section("world", Need::Required)) checkWorldGeometry(*w, s);
  return s;
}

}  // namespace sim::yaml
