# bailey_loop: the simulation of Bailey, Nieto, Guivant, Stevens and Nebot ("Consistency of the
# EKF-SLAM algorithm", IROS 2006): a car-like vehicle (wheelbase 4 m) at 3 m/s steered toward the
# waypoints of a closed loop of about 635 m (the example map of Bailey's simulator, 35 landmarks),
# noisy speed and steer controls every 0.025 s (0.3 m/s, 3 deg), range-bearing returns of the
# landmarks within 30 m in its frontal half-disc every 0.2 s (0.1 m, 1 deg). For: the study of
# when the standard EKF becomes inconsistent as the heading uncertainty grows (docs/planar-slam.md,
# sections 11, 13 and 15). Switch the filter with --set estimator.type=ideal_ekf (and others).
name: bailey_loop
duration: 400.0               # longer than the loop (about 219 s): the run ends with the loop
seed: 1
robot:
  course: bailey_loop
  speed: 3.0                  # [m/s]
  max_steer_deg: 30
  max_steer_rate_deg: 20      # [deg/s]
  wheelbase: 4.0              # [m]
  dt: 0.025                   # control interval [s]
  observe_every: 8            # control steps per scan: every 0.2 s
  at_waypoint: 1.0            # [m]
  loops: 1
  sigma_speed: 0.3            # [m/s]
  sigma_steer_deg: 3.0
  max_range: 30.0             # [m]
  sigma_range: 0.1            # [m]
  sigma_bearing_deg: 1.0
estimator:
  type: ekf_slam
  fastslam: {particles: 300, resample_threshold: 0.5}
