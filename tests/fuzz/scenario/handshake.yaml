# handshake: a hand-held camera held still (no base motion, hand-shake only) watching a
# person cross the room at constant velocity 4 to 5 m away.
# For: the observability study of bearing-only tracking. From a still camera a
# constant-velocity target is unobservable; the small hand-shake translation makes it
# observable, weakly. Sweep camera.jitter.translation_mm to see by how much.
name: handshake
duration: 20.0
seed: 3
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: static
    position: [-3.0, 0.0, 1.5]
    look_at: [3.0, 0.0, 1.2]
  jitter:
    translation_mm: 2.0
    rotation_deg: 0.3
    band_hz: [0.5, 5]
world:
  fixed_map: true     # the same feature points in every run (per-feature statistics)
  walls:
    - {name: far,   from: [4, -4],  to: [4, 4]}
    - {name: left,  from: [4, 4],   to: [-4, 4]}
    - {name: right, from: [-4, -4], to: [4, -4]}
  points:
    - {type: walls, count: 200}
    - {type: ground, count: 60, min: [-2, -3.5], max: [3.8, 3.5]}
  objects:
    - name: walker
      shape: box
      size: [0.3, 0.5]
      height: 1.7
      position: [1.5, -3.0]
      yaw_deg: 90
      features: 30
      behaviour: {type: constant_velocity, velocity: [0.0, 0.3]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 20
  occlusion: true
  pixel_sigma_px: 0.5
estimator:
  # Trackers only, on the known camera: the setting of the observability study.
  type: bot
  trackers:
    ego_motion: known_camera
    # The prior's means drawn around the truth, so that NEES is chi-square from the start.
    init: truth_sampled
    # The walker is 4-5 m away (w about 0.22) and walks at 0.3 m/s; 2 sigma of w reaches 0.
    prior: {inverse_depth_mean: 0.22, inverse_depth_sigma: 0.11, sigma_velocity: 0.5}
    # The target moves at exactly constant velocity: process noise above its (zero)
    # acceleration makes the best-determined directions conservative (0.02 m/s^2 gave ANEES
    # 3.1 of 6 in handshake); 1e-5 is "none" while keeping Q positive (docs/bot.md).
    sigma_acc: 1.0e-5
