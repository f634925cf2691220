# room_static: a static 8 m x 6 m room, the camera orbiting its centre with hand-shake.
# For: MonoSLAM consistency without moving objects (the baseline every dynamic scene is
# compared with), static-scene false-alarm rates of the classifier.
name: room_static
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
estimator:
  type: monoslam
  landmark: inverse_scaling
  # Inverse-depth prior matched to the room: features are first seen 2.3-6 m away (true w
  # 0.16-0.44, mean 0.25 over 50 runs), and sigma = mean / 2 puts w = 0 (infinity) at 2 sigma.
  prior: {inverse_depth_mean: 0.25, inverse_depth_sigma: 0.125}
  # The RMS of the true acceleration (truth_cam_rates.csv, 20 s): 0.14 m/s^2 per axis for the
  # centre (orbit plus hand-shake) and 0.41 rad/s^2 for the rotation (mostly hand-shake).
  process_noise: {linear_acc: 0.14, angular_acc: 0.41}
  max_new_per_frame: 1
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
