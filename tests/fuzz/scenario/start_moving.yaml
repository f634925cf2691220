# start_moving: the static room of room_static with a cart (0.6 m x 0.4 m, 1 m tall, 30
# features) near the west wall that stands still for 8 s, long enough for its features to be
# classified static and mapped, and then rolls east at 0.3 m/s, along the orbiting camera's
# line of sight (rolling south, parallel to the camera's motion, it would sit in the blind
# spot of scenarios/blind_spot.yaml). MonoSLAMBOT's consistency watch must
# notice the mapped cart features' innovations turning inconsistent, take them out of the map
# and classify them again (now moving), before they corrupt the camera estimate.
# For: the re-test of map features (docs/classification.md, "Objects that start to move").
name: start_moving
duration: 16.0
seed: 4
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: orbit
    center: [0, 0, 1.2]
    radius: 1.5
    height: 1.5
    angular_rate_deg: 9
    start_angle_deg: -90
  jitter:
    translation_mm: 0.3
    rotation_deg: 0.05
    band_hz: [0.5, 5]
world:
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
  objects:
    - name: cart
      shape: box
      size: [0.6, 0.4]
      height: 1.0
      position: [-2.8, 1.0]
      features: 30
      behaviour: {type: constant_velocity, velocity: [0.3, 0.0], start_after: 8.0}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 20
  occlusion: true
  pixel_sigma_px: 1.0
estimator:
  type: monoslambot
  landmark: inverse_scaling
  prior: {inverse_depth_mean: 0.25, inverse_depth_sigma: 0.125}
  process_noise: {linear_acc: 0.14, angular_acc: 0.41}
  max_new_per_frame: 3
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
  classifier: {alpha: 0.01}
  trackers:
    prior: {inverse_depth_mean: 0.3, inverse_depth_sigma: 0.15, sigma_velocity: 0.5}
