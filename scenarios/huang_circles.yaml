# huang_circles: the simulation of Huang, Mourikis and Roumeliotis (IJRR 2010): a unicycle robot
# driving circles of radius 8 m at v = 0.2 m/s, w = 0.025 rad/s for 2500 steps of 1 s (about ten
# loops) among 20 point landmarks, observed by range and bearing within 0.5-5 m all round. For:
# the consistency of planar EKF-SLAM (docs/planar-slam.md, sections 4, 6 and 15): the standard
# EKF's robot-pose ANEES leaves its band, the ideal, FEJ and OC EKFs stay in it. Switch the
# filter with --set estimator.type=ideal_ekf (fej_ekf, oc_ekf, robocentric_ekf, fastslam).
# The noise values are documented choices (docs/planar-slam.md, section 4), not the paper's.
name: huang_circles
duration: 2500.0
seed: 1
robot:
  course: huang_circle
  speed: 0.2                  # [m/s]
  turn_rate_deg: 1.4323944878 # 0.025 rad/s
  dt: 1.0                     # odometry and scan interval [s]
  landmarks: 20               # spread in angle about the circle, 1-3 m off it (shared by every run)
  landmark_clearance: 1.0
  landmark_spread: 3.0
  min_range: 0.5
  max_range: 5.0
  sigma_speed_fraction: 0.02  # odometry speed sd: 2 % of v
  sigma_turn_rate_deg: 0.3    # odometry turn-rate sd [deg/s]
  sigma_range: 0.1            # [m]
  sigma_bearing_deg: 5.0
estimator:
  type: ekf_slam
  fastslam: {particles: 300, resample_threshold: 0.5}
