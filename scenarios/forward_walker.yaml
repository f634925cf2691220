# forward_walker: the camera walks straight down a corridor (4 m wide, 30 m long) at 1 m/s
# with hand-shake, behind a person who walks the same way a little faster (1.1 m/s, 3 m ahead
# at the start, moving away). Forward motion gives little parallax: the walker's rays hardly
# turn, and so do those of the points far ahead (the end wall, wall points first seen 15-25 m
# away), which is what the classifier needs before it decides. Side points pass by quickly
# and leave the view for good.
# For: MonoSLAMBOT's map maintenance (docs/classification.md, section 6, "Map maintenance"):
# features given up for lack of parallax are classified again once parallax has come, lost
# ones are started again, and the map keeps a target number of visible features
# (docs/results.md, "Map maintenance in forward motion").
name: forward_walker
duration: 15.0
seed: 11
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: linear
    position: [-2.0, 0.0, 1.5]
    yaw_deg: 0
    velocity: [1.0, 0.0, 0.0]
  jitter:
    translation_mm: 1.5
    rotation_deg: 0.3
    band_hz: [0.5, 5]
world:
  # A known target in view at the start, 4.5-8.5 m ahead, spanning depth and clear of the
  # walker's shadow: six floor points, four on each side wall. Fourteen, so that the first
  # second, before the classifier's first decisions (rays 0.3 m apart: 0.6 m of travel at
  # least), fuses 12 or more.
  target:
    points: [[2.5, -0.6, 0.0], [3.0, -1.3, 0.0], [4.0, -0.4, 0.0], [4.5, -1.1, 0.0], [3.5, 1.4, 0.0], [5.0, 1.5, 0.0],
             [3.5, 1.95, 1.8], [4.5, 1.95, 0.9], [5.0, 1.95, 2.2], [6.0, 1.95, 1.4],
             [4.0, -1.95, 2.0], [4.8, -1.95, 1.0], [5.5, -1.95, 1.7], [6.5, -1.95, 0.6]]
    sigma_mm: 1.0
  walls:
    - {name: left,  from: [-4, 2],  to: [26, 2]}
    - {name: right, from: [26, -2], to: [-4, -2]}
    - {name: end,   from: [26, 2],  to: [26, -2]}
    - {name: back,  from: [-4, -2], to: [-4, 2]}
  points:
    - {type: walls, count: 700}
    - {type: ground, count: 250, min: [-3.8, -1.9], max: [25.8, 1.9]}
  objects:
    - name: walker_ahead
      shape: box
      size: [0.3, 0.5]
      height: 1.7
      position: [1.0, 0.3]
      features: 30
      behaviour: {type: constant_velocity, velocity: [1.1, 0.0]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 25
  occlusion: true
  pixel_sigma_px: 1.0
estimator:
  type: monoslambot
  landmark: inverse_scaling
  # Features are first seen 3-25 m away: mean inverse depth 0.15, 2 sigma reaching 0.
  prior: {inverse_depth_mean: 0.15, inverse_depth_sigma: 0.075}
  # As room_walkers: the hand-shake dominates the true acceleration.
  process_noise: {linear_acc: 0.7, angular_acc: 2.4}
  max_new_per_frame: 1
  # Map maintenance (docs/monoslam.md, "Map maintenance"): keep 20 map features in view (the
  # grid's 20 cells, then the farthest measurements), forget features out of view for 1 s
  # when the map is full (those behind the camera never come back), and let a feature deleted
  # for failed matches (hidden by the walker) start again after 1 s. Without them the
  # map filled with the features left behind and fused fewer than 12 from about the 6th
  # second on (docs/results.md).
  target_visible: 20
  forget_after_frames: 30
  reinit_after_frames: 30
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
  trackers:
    modes:
      - {sigma_acc: 0.1, sigma_acc_vertical: 0.1, sojourn_s: 3}
      - {sigma_acc: 3.0, sigma_acc_vertical: 3.0, sojourn_s: 3}
  # Classifier as in room_walkers, but keyframes 0.2 m apart: at 1 m/s the default 0.05 m
  # keeps 16 keyframes over 0.8 m of travel, less than the 1-2 m over which a wall point 5-8 m
  # ahead turns its ray by the 2 deg a kept ray needs, so its rays were dropped with their
  # keyframes before a decision.
  # reopen_on_parallax: a candidate given up while far ahead is classified again once its ray
  # has turned by the 4 deg two more rays need (docs/classification.md, section 2).
  classifier:
    alpha: 0.001
    min_baseline: 0.3
    keyframe_baseline: 0.2
    reopen_on_parallax: true
    consistency_window: 8
    consistency_probability: 0.99
