# huang_walkers: Huang's circles (huang_circles.yaml, same robot, landmarks and noise) with the
# robot as a Box2D body in a walled room shared with two people: one walking back and forth
# across the circle, one wandering at random. The landmarks are poles; the range-bearing model
# (robot.sensor) sees a pole only when the ray to it meets no person, wall or other pole, so
# people hide landmarks, and where one walks into the robot it pushes the robot, which its
# odometry (the commanded velocities) does not report. For: the planar filters' consistency when
# the world moves (docs/planar-slam.md, section 15.8). Switch the filter with --set
# estimator.type=ideal_ekf (fej_ekf, oc_ekf, robocentric_ekf, fastslam).
name: huang_walkers
duration: 1000.0
seed: 1
robot:
  course: huang_circle
  speed: 0.2                  # [m/s]
  turn_rate_deg: 1.4323944878 # 0.025 rad/s: a circle of radius 8 m about (0, 8) every 251 s
  dt: 1.0                     # odometry and scan interval [s]
  landmarks: 20
  landmark_clearance: 1.0
  landmark_spread: 3.0
  min_range: 0.5
  max_range: 5.0
  sigma_speed_fraction: 0.02
  sigma_turn_rate_deg: 0.3
  sigma_range: 0.1
  sigma_bearing_deg: 5.0
  truth: box2d
  radius: 0.3                 # the robot's disc [m]
  substeps: 8                 # Box2D steps of 0.125 s per control step
  sensor: {min_range: 0.5, max_range: 5.0, sigma_range: 0.1, sigma_bearing_deg: 5.0, occlusion: true, pole_radius: 0.1}
  walls:                      # a room round the landmarks (they lie within 11 m of (0, 8))
    - {name: south, from: [-12.5, -4.5], to: [12.5, -4.5]}
    - {name: east, from: [12.5, -4.5], to: [12.5, 20.5]}
    - {name: north, from: [12.5, 20.5], to: [-12.5, 20.5]}
    - {name: west, from: [-12.5, 20.5], to: [-12.5, -4.5]}
  objects:
    - name: crosser             # across the circle along y = 8, through the robot's path at x = -8 and 8
      shape: box
      size: [0.5, 0.3]
      height: 1.7
      position: [-3, 8]
      behaviour: {type: waypoints, points: [[11.5, 8], [-11.5, 8]], speed: 0.5, loop: true}
    - name: wanderer            # a random walk at 0.4 m/s, turning off the walls
      shape: circle
      radius: 0.25
      height: 1.7
      position: [2, 6]
      behaviour: {type: random_walk, speed: 0.4, heading_noise_deg: 30}
estimator:
  type: ekf_slam
  fastslam: {particles: 300, resample_threshold: 0.5}
