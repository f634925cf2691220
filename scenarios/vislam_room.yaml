# vislam_room: the static room of room_static carried by hand with a small stereo rig (0.12 m
# baseline) and an IMU giving body velocities at 200 Hz. For: the visual-inertial EKF on SE(3)
# at close range (points 1.5-6 m away), beside the street-scale vislam_loop (docs/vislam.md).
name: vislam_room
duration: 20.0
seed: 1
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: orbit
    center: [0, 0, 1.2]
    radius: 1.5
    height: 1.5
    angular_rate_deg: 9        # one full turn in 40 s; half a turn in this run
    start_angle_deg: -90
  jitter:                  # small hand-shake: the consistency study's setting
    translation_mm: 0.3
    rotation_deg: 0.05
    band_hz: [0.5, 5]
world:
  # A known target in view at the start, fixing frame and scale: six points on the north
  # wall and four on the floor, so that it spans depth (a planar target facing the camera
  # leaves translation and rotation nearly indistinguishable, and the filter then fails).
  target:
    points: [[-0.8, 2.95, 0.3], [0.0, 2.95, 0.3], [0.8, 2.95, 0.3],
             [-0.8, 2.95, 1.0], [0.0, 2.95, 1.0], [0.8, 2.95, 1.0],
             [-0.6, 0.5, 0.0], [0.6, 0.5, 0.0], [-1.0, 1.5, 0.0], [1.0, 1.5, 0.0]]
    sigma_mm: 1.0
  walls:
    - {name: south, from: [-4, -3], to: [4, -3]}
    - {name: east,  from: [4, -3],  to: [4, 3]}
    - {name: north, from: [4, 3],   to: [-4, 3]}
    - {name: west,  from: [-4, 3],  to: [-4, -3]}
  obstacles:
    - {name: table, shape: box, size: [1.2, 0.8], height: 0.75, position: [2.2, 1.2], yaw_deg: 20}
    - {name: pillar, shape: circle, radius: 0.25, height: 2.5, position: [-2.0, -1.0]}
  points:
    - {type: walls, count: 240}
    - {type: obstacles, count: 40}
    - {type: ground, count: 80, min: [-3.8, -2.8], max: [3.8, 2.8]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 20
  occlusion: true
  pixel_sigma_px: 1.0
  stereo: {baseline: 0.12, min_disparity_px: 1.0}
sensors:
  - imu:
      output: velocity
      rate_hz: 200
      velocity_noise_density: 0.005
      gyro_noise_density: 1.0e-3
      gyro_random_walk: 0
estimator:
  type: vislam
  vislam:
    mode: slam
    error_form: invariant
    # As vislam_loop (docs/vislam.md): 50 runs, 99.5 % / 93.5 % of frames in band at seeds 1 / 2
    # (XYZ landmarks with the hold: 100 % / 91.3 %).
    landmarks: anchored_inverse_depth
    twist_integration: trapezoid
    max_landmarks: 100
    drop_after_frames: 10
    max_depth: 20
  initial: {sigma_position_mm: 1, sigma_orientation_deg: 0.05}
