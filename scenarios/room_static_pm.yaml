# room_static_pm: the static room of room_static, the camera's truth drawn from MonoSLAM's own
# process model (camera.jitter type process_model) and the filter given the same figures.
# For: a consistency test of MonoSLAM that measures linearisation and parametrization, not
# model mismatch (docs/consistency.md sec. 6). The base trajectory is a constant-velocity
# glide with a fixed orientation, itself a path of the constant-velocity model, so truth and
# filter share one model exactly: per frame the velocity gains an impulse of sd
# linear_acc / 30 m/s per axis and the angular velocity one of sd angular_acc / 30 rad/s.
name: room_static_pm
duration: 10.0
seed: 1
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: linear
    position: [-0.75, -1.5, 1.5]
    velocity: [0.15, 0, 0]     # 1.5 m across the room in 10 s, facing the north wall
    yaw_deg: 90
    pitch_deg: -16
  jitter:
    type: process_model
    # Random walks of the velocities: after 10 s the position has wandered about 0.33 m and
    # the orientation about 9.5 deg (1 sd per axis) from the glide.
    linear_acc: 0.1            # m/s^2
    angular_acc: 0.05          # rad/s^2
world:
  # The known target of room_static: six points on the north wall and four on the floor.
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
  prior: {inverse_depth_mean: 0.25, inverse_depth_sigma: 0.125}
  # Equal to the truth's camera.jitter figures: the filter's model is the truth's.
  process_noise: {linear_acc: 0.1, angular_acc: 0.05}
  max_new_per_frame: 1
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
