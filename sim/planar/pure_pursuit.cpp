#include "sim/planar/pure_pursuit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "slam/planar/bicycle_motion.hpp"

namespace sim {

WaypointPath::WaypointPath(std::vector<slam::Vec2> points, bool closed) : points_(std::move(points)), closed_(closed) {
  if (points_.size() < 2) throw std::invalid_argument("WaypointPath: expected at least 2 points");
  for (const slam::Vec2& p : points_)
    if (!p.allFinite()) throw std::invalid_argument("WaypointPath: expected finite points");
  if (closed_ && (points_.front() - points_.back()).norm() > 1e-9) points_.push_back(points_.front());
  cumulative_.push_back(0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) cumulative_.push_back(cumulative_.back() + (points_[i] - points_[i - 1]).norm());
  if (!(length() > 0.0)) throw std::invalid_argument("WaypointPath: the points are all the same");
}

slam::Vec2 WaypointPath::pointAt(double s) const {
  const double L = length();
  s = closed_ ? s - L * std::floor(s / L) : std::clamp(s, 0.0, L);
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_.begin()), points_.size() - 1);
  const std::size_t a = i - 1;
  const double seg = cumulative_[i] - cumulative_[a];
  const double f = seg > 0.0 ? (s - cumulative_[a]) / seg : 0.0;
  return points_[a] + f * (points_[i] - points_[a]);
}

double WaypointPath::project(const slam::Vec2& p, double s_from, double window, double* cross_track) const {
  const double L = length();
  double best_d = INFINITY, best_s = s_from;
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const slam::Vec2 a = points_[i], d = points_[i + 1] - a;
    const double seg = d.squaredNorm();
    const double f = seg > 0.0 ? std::clamp((p - a).dot(d) / seg, 0.0, 1.0) : 0.0;
    double s = cumulative_[i] + f * std::sqrt(seg);
    if (window > 0.0) {
      // Unwrap s to the copy nearest after s_from (a closed path's progress grows past its length).
      if (closed_) s += L * std::round((s_from + 0.5 * window - s) / L);
      if (s < s_from - 1e-9 || s > s_from + window) continue;
    }
    const double dist = (p - (a + f * d)).norm();
    if (dist < best_d) best_d = dist, best_s = s;
  }
  if (cross_track) *cross_track = best_d;
  return best_s;
}

PursuitCommand purePursuit(const WaypointPath& path, const slam::Vec3& x, double s_prev, const PurePursuitOptions& o) {
  PursuitCommand c;
  c.progress = path.project(x.head<2>(), s_prev, o.search_window, &c.cross_track);
  if (!std::isfinite(c.cross_track)) c.progress = path.project(x.head<2>(), 0.0, 0.0, &c.cross_track);
  c.target = path.pointAt(c.progress + o.lookahead);
  // The target in the robot frame; the arc through the origin tangent to x and through it.
  const slam::Vec2 r = slam::rotation2(x(2)).transpose() * (c.target - x.head<2>());
  const double l2 = std::max(r.squaredNorm(), 1e-12);
  c.curvature = 2.0 * r.y() / l2;
  c.speed = std::abs(c.curvature) > 0.0 ? std::min(o.max_speed, std::sqrt(o.max_lateral_acc / std::abs(c.curvature)))
                                        : o.max_speed;
  c.speed = std::max(c.speed, o.min_speed);
  return c;
}

double steerForCurvature(double kappa, double wheelbase, double max_steer) {
  return std::clamp(std::atan(wheelbase * kappa), -max_steer, max_steer);
}

void writeDrivenPath(const std::string& path, const std::vector<DrivenPose>& poses) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error(path + ": cannot write the driven path");
    f << "# t x y z qx qy qz qw yaw (driven path: poses in the world frame, yaw [rad])\n";
    char line[256];
    for (const DrivenPose& p : poses) {
      const double h = 0.5 * p.x(2);
      std::snprintf(line, sizeof line, "%.9f %.17g %.17g 0 0 0 %.17g %.17g %.17g\n", p.t, p.x(0), p.x(1), std::sin(h),
                    std::cos(h), p.x(2));
      f << line;
    }
    if (!f) throw std::runtime_error(path + ": writing the driven path failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot rename the driven path into place");
}

std::vector<DrivenPose> readDrivenPath(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open the driven path");
  std::vector<DrivenPose> out;
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double v[9];
    for (double& x : v)
      if (!(in >> x) || !std::isfinite(x))
        throw std::runtime_error(path + ":" + std::to_string(n) + ": expected 9 numbers t x y z qx qy qz qw yaw");
    out.push_back(DrivenPose{v[0], slam::Vec3(v[1], v[2], v[8])});
  }
  return out;
}

WaypointPath baileyCoursePath(const slam::BaileyLoopConfig& c) {
  std::vector<slam::Vec2> wp = {slam::Vec2::Zero()};
  for (const slam::Vec2& p : c.waypoints.empty() ? slam::baileyExampleWaypoints() : c.waypoints) wp.push_back(p);
  return WaypointPath(wp, true);
}

namespace {

// Accumulates the course figures step by step.
struct CourseMeter {
  const WaypointPath& path;
  double s = 0.0, se = 0.0;
  long n = 0;
  CourseDrive* d;
  void at(const slam::Vec3& x, double t, double window) {
    double e = 0.0;
    s = path.project(x.head<2>(), s, window, &e);
    se += e * e;
    ++n;
    d->cross_track_max = std::max(d->cross_track_max, e);
    if (d->lap_time < 0.0 && s >= path.length()) d->lap_time = t;
  }
  void finish() {
    d->distance = s;
    d->cross_track_rms = n > 0 ? std::sqrt(se / n) : 0.0;
  }
};

}  // namespace

CourseDrive purePursuitCourse(const slam::BaileyLoopConfig& c, const PurePursuitOptions& o) {
  const WaypointPath path = baileyCoursePath(c);
  CourseDrive d;
  d.path_length = path.length();
  const double laps = path.length() * c.loops;
  const double max_steps = 100.0 * laps / (std::max(o.min_speed, 1e-3) * c.dt) + 1e4;
  const double max_delta = c.max_steer_rate * c.dt;
  CourseMeter meter{path, 0.0, 0.0, 0, &d};
  slam::Vec3 x = slam::Vec3::Zero();
  double steer = 0.0, s = 0.0;
  for (long k = 0;; ++k) {
    if (static_cast<double>(k) > max_steps)
      throw std::invalid_argument("pure pursuit does not complete the course (" + std::to_string(c.loops) +
                                  " laps of " + std::to_string(path.length()) + " m): check lookahead and speeds");
    const PursuitCommand pc = purePursuit(path, x, s, o);
    s = pc.progress;
    meter.at(x, static_cast<double>(k) * c.dt, o.search_window);
    if (s >= laps) break;
    const double want = steerForCurvature(pc.curvature, c.wheelbase, c.max_steer);
    steer = std::clamp(steer + std::clamp(want - steer, -max_delta, max_delta), -c.max_steer, c.max_steer);
    d.commands.emplace_back(pc.speed, steer);
    x = slam::odometryMotion(x, slam::bicycleIncrement(pc.speed, steer, c.dt, c.wheelbase));
  }
  meter.finish();
  d.duration = static_cast<double>(d.commands.size()) * c.dt;
  return d;
}

CourseDrive scoreCourse(const slam::BaileyLoopConfig& c, const std::vector<slam::Vec2>& commands) {
  const WaypointPath path = baileyCoursePath(c);
  CourseDrive d;
  d.path_length = path.length();
  d.commands = commands;
  CourseMeter meter{path, 0.0, 0.0, 0, &d};
  slam::Vec3 x = slam::Vec3::Zero();
  const double window = std::max(20.0, 4.0 * c.speed);  // progress searched this far ahead each step [m]
  for (std::size_t k = 0; k < commands.size(); ++k) {
    meter.at(x, static_cast<double>(k) * c.dt, window);
    x = slam::odometryMotion(x, slam::bicycleIncrement(commands[k](0), commands[k](1), c.dt, c.wheelbase));
  }
  meter.at(x, static_cast<double>(commands.size()) * c.dt, window);
  meter.finish();
  d.duration = static_cast<double>(commands.size()) * c.dt;
  return d;
}

}  // namespace sim
