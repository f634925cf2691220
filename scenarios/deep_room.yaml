# deep_room: the orbit and known target of room_static in a hall of 24 m x 16 m, so that most
# features are first seen 6-14 m away, beyond the 0.5-5 m depth range of Davison's particle
# initialisation (SceneLib's default): the case where that range is wrong by construction.
# Four pillars and the floor give some features nearer than 5 m.
# For: the comparison of delayed particle initialisation (landmark: particle_xyz) with the
# undelayed inverse parametrizations (docs/results.md, "Delayed particle initialisation").
name: deep_room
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
    angular_rate_deg: 9
    start_angle_deg: -90
  jitter:
    translation_mm: 0.3
    rotation_deg: 0.05
    band_hz: [0.5, 5]
world:
  # room_static's ten target points (spanning depth 2-4.5 m from the first camera), here
  # free-standing markers in the hall.
  target:
    points: [[-0.8, 2.95, 0.3], [0.0, 2.95, 0.3], [0.8, 2.95, 0.3],
             [-0.8, 2.95, 1.0], [0.0, 2.95, 1.0], [0.8, 2.95, 1.0],
             [-0.6, 0.5, 0.0], [0.6, 0.5, 0.0], [-1.0, 1.5, 0.0], [1.0, 1.5, 0.0]]
    sigma_mm: 1.0
  walls:
    - {name: south, from: [-12, -8], to: [12, -8]}
    - {name: east,  from: [12, -8],  to: [12, 8]}
    - {name: north, from: [12, 8],   to: [-12, 8]}
    - {name: west,  from: [-12, 8],  to: [-12, -8]}
  obstacles:
    - {name: pillar_ne, shape: circle, radius: 0.3, height: 4.0, position: [4.0, 3.5]}
    - {name: pillar_nw, shape: circle, radius: 0.3, height: 4.0, position: [-4.0, 3.5]}
    - {name: pillar_se, shape: circle, radius: 0.3, height: 4.0, position: [4.0, -3.5]}
    - {name: pillar_sw, shape: circle, radius: 0.3, height: 4.0, position: [-4.0, -3.5]}
  points:
    - {type: walls, count: 320}
    - {type: obstacles, count: 40}
    - {type: ground, count: 120, min: [-11.8, -7.8], max: [11.8, 7.8]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 30
  occlusion: true
  pixel_sigma_px: 1.0
estimator:
  type: monoslam
  landmark: inverse_scaling
  # Inverse-depth prior for a hall whose features are first seen 3-14 m away (mean inverse
  # depth about 0.12), sigma = mean / 2 putting infinity at 2 sigma; XYZ gets a depth prior of
  # the same spread in depth.
  prior: {inverse_depth_mean: 0.12, inverse_depth_sigma: 0.06, depth_mean: 8.0, depth_sigma: 4.0}
  process_noise: {linear_acc: 0.14, angular_acc: 0.41}
  max_new_per_frame: 1
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
  # The delayed initialisation's settings, SceneLib's defaults written out (used with
  # --set estimator.landmark=particle_xyz).
  particle: {count: 100, min_depth: 0.5, max_depth: 5.0, prune_probability: 0.05, convert_ratio: 0.3,
             max_failed_matches: 10}
