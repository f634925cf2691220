#pragma once
// Multi-object tracking of detected boxes: one Kalman filter per object with a constant-velocity
// model of its box centre in the image (white-noise acceleration, Bar-Shalom, Li and
// Kirubarajan, "Estimation with Applications to Tracking and Navigation", 2001, sec. 6.3.2),
// chi-square gating of each detection, optimal assignment of detections to tracks (the
// Hungarian method on the squared Mahalanobis distances, slam/detection/assignment.hpp), track
// birth from an unassigned detection, confirmation after min_hits consecutive updates, death
// of a tentative track at its first miss and of a confirmed one after more than max_misses
// consecutive misses. The box size is not in the filter: it is
// smoothed exponentially (an approximation: the size of a walker's blob changes by occlusion and
// merging, which a Gaussian model would not describe either).

#include <Eigen/Core>
#include <vector>

#include "slam/detection/box.hpp"

namespace slam::detection {

struct TrackerOptions {
  double frame_dt = 0.1;          ///< time between frames [s] (vtest.avi: 10 fps)
  double accel_sd = 40.0;         ///< white-noise acceleration of a box centre, per axis [px/s^2/sqrt(Hz)]
  double measurement_sd = 4.0;    ///< noise of a detected box centre, per axis [px]
  double initial_speed_sd = 40.0; ///< prior sd of a new track's velocity, per axis [px/s]
  double gate_chi2 = 13.8;        ///< gate on the squared Mahalanobis distance (2 dof; 13.8: 99.9 %)
  int min_hits = 3;               ///< consecutive updates before a track is confirmed (reported)
  int max_misses = 5;             ///< a confirmed track survives this many consecutive frames without a detection
  double size_smoothing = 0.5;    ///< weight of a new detection's width and height in the track's box
};

struct Track {
  int id = 0;                 ///< 1, 2, ... in order of birth
  Eigen::Vector4d x;          ///< [u, v, du/dt, dv/dt]: box centre [px] and its velocity [px/s]
  Eigen::Matrix4d P;          ///< covariance of x
  double w = 0.0, h = 0.0;    ///< smoothed box size [px]
  int hits = 0;               ///< consecutive frames with a detection
  int misses = 0;             ///< consecutive frames without one
  int age = 0;                ///< frames since birth
  bool confirmed = false;
  bool updated = false;       ///< a detection was assigned in the last step
  Box box() const { return Box{x(0) - 0.5 * w, x(1) - 0.5 * h, w, h}; }
};

class ObjectTracker {
 public:
  explicit ObjectTracker(const TrackerOptions& options = {});

  /// One frame: predict every track by frame_dt, assign `detections` (boxes; their centres are
  /// the measurements), update, give birth and remove dead tracks. Returns, per detection, the id
  /// of the track it was assigned to or that it started.
  std::vector<int> step(const std::vector<Box>& detections);

  /// Live tracks after the last step (tentative and confirmed).
  const std::vector<Track>& tracks() const { return tracks_; }
  /// Confirmed tracks updated in the last step: what a tracker reports for the frame.
  std::vector<Track> reported() const;
  const TrackerOptions& options() const { return options_; }

  /// The model, for tests: state transition and process noise over dt.
  static Eigen::Matrix4d transition(double dt);
  Eigen::Matrix4d processNoise(double dt) const;

 private:
  TrackerOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
};

}  // namespace slam::detection
