#pragma once
// Pure-pursuit waypoint following (R. C. Coulter, "Implementation of the pure pursuit path
// tracking algorithm", CMU-RI-TR-92-01, 1992; as in F1TENTH): the point of the path a lookahead
// distance ahead of the robot's progress is the target, the arc through it from the robot's
// pose gives the curvature kappa = 2 y_r / L_d^2 (y_r its lateral offset in the robot frame),
// a car steers atan(wheelbase kappa), a unicycle turns at v kappa; the speed follows a lateral
// acceleration limit, v = min(v_max, sqrt(a_lat / |kappa|)). With the path, its cross-track
// error and progress, and a driven-path file (t x y z qx qy qz qw yaw) that the follower can
// replay. docs/planar-slam.md, section 15.7.

#include <string>
#include <vector>

#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/planar_motion.hpp"

namespace sim {

/// A polyline of waypoints [m], closed (a loop: the last point joins the first) or open.
class WaypointPath {
 public:
  /// At least 2 distinct points; throws std::invalid_argument otherwise.
  WaypointPath(std::vector<slam::Vec2> points, bool closed);
  double length() const { return cumulative_.back(); }
  bool closed() const { return closed_; }
  /// The point at arc length s (wrapped on a closed path, clamped on an open one).
  slam::Vec2 pointAt(double s) const;
  /// The arc length of the path point closest to p, searched within [s_from, s_from + window]
  /// (the whole path if window <= 0), and the distance to it (the cross-track error) [m].
  double project(const slam::Vec2& p, double s_from, double window, double* cross_track) const;

 private:
  std::vector<slam::Vec2> points_;  // closed: the first point repeated at the end
  std::vector<double> cumulative_;
  bool closed_;
};

struct PurePursuitOptions {
  double lookahead = 6.0;        ///< L_d [m]; typical 1-3 x the distance covered in a second
  double max_speed = 3.0;        ///< [m/s]
  double min_speed = 0.5;        ///< [m/s]
  double max_lateral_acc = 2.0;  ///< v^2 |kappa| limit [m/s^2]
  double search_window = 20.0;   ///< progress is searched this far ahead of the last [m]
};

struct PursuitCommand {
  double curvature = 0.0;    ///< [1/m], positive to the left
  double speed = 0.0;        ///< [m/s]
  double progress = 0.0;     ///< arc length of the closest path point [m]
  double cross_track = 0.0;  ///< distance to the path [m]
  slam::Vec2 target = slam::Vec2::Zero();  ///< the lookahead point [m]
};

/// The command at pose x [x, y, phi], progress last known at s_prev [m].
PursuitCommand purePursuit(const WaypointPath& path, const slam::Vec3& x, double s_prev, const PurePursuitOptions& o);

/// Steer of a car of wheelbase L [m] following curvature kappa, limited to +-max_steer [rad].
double steerForCurvature(double kappa, double wheelbase, double max_steer);

/// How a car drove Bailey's course (robot.driver, docs/planar-slam.md section 15.7): the
/// (speed, steer) of every control step and what they give along the course path, the closed
/// polyline origin -> waypoints -> origin, measured on the kinematic bicycle from the origin
/// heading +x (the generator's truth).
struct CourseDrive {
  std::vector<slam::Vec2> commands;   ///< (speed [m/s], steer [rad]) per control step
  double duration = 0.0;              ///< commands x dt [s]
  double distance = 0.0;              ///< progress along the course path at the end [m]
  double path_length = 0.0;           ///< one lap of the course path [m]
  double lap_time = -1.0;             ///< time at which the progress first passed one lap [s]; -1: never
  double cross_track_rms = 0.0, cross_track_max = 0.0;  ///< distance to the path over the control steps [m]
};

/// The course path of a Bailey configuration: origin, then its waypoints (the example map's
/// when empty), closed.
WaypointPath baileyCoursePath(const slam::BaileyLoopConfig& c);

/// Pure pursuit round the course path, config.loops laps, on the kinematic bicycle of c (its
/// wheelbase, dt, max_steer and max_steer_rate: the pursuit's steer is rate-limited and clamped
/// as Bailey's controller's is). The speed follows o (o.max_speed, lateral-acceleration limit).
/// Throws std::invalid_argument when the laps are not completed within 100 x the path at
/// min_speed (a follower that cannot make the course).
CourseDrive purePursuitCourse(const slam::BaileyLoopConfig& c, const PurePursuitOptions& o);

/// The same figures for given commands (e.g. Bailey's own waypoint steering), driven from the
/// origin heading +x.
CourseDrive scoreCourse(const slam::BaileyLoopConfig& c, const std::vector<slam::Vec2>& commands);

/// One logged pose of a driven path.
struct DrivenPose {
  double t = 0.0;
  slam::Vec3 x = slam::Vec3::Zero();  ///< [x, y, yaw]
};
/// Writes `t x y z qx qy qz qw yaw` per line (z = 0, the quaternion of the yaw about z; a
/// header comment line first). Throws std::runtime_error naming the file if it cannot be written.
void writeDrivenPath(const std::string& path, const std::vector<DrivenPose>& poses);
/// Reads such a file; throws std::runtime_error "path:line: what was expected".
std::vector<DrivenPose> readDrivenPath(const std::string& path);

}  // namespace sim
