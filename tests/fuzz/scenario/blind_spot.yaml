# blind_spot: the known blind spot of classifying by ray incidence. The camera walks straight
# down a corridor at 0.5 m/s (no hand-shake). A companion walks alongside, 1.5 m to the left
# and 4 m ahead, at half the camera's speed in the same direction: its position is then
# p(t) = c(t)/2 + Q/2 for a fixed point Q (8 m ahead), so each of its viewing rays passes
# through Q and the rays are exactly those of a static point at Q. A crosser walks across the
# corridor further down for contrast. The classifier and the trackers ride on the true camera.
# For: showing that the ray-bundle test calls the companion static (at the rate 1 - alpha)
# while it catches the crosser; the epipolar baseline misses every motion inside an epipolar
# plane as well (override estimator.classifier.method=epipolar). docs/classification.md.
name: blind_spot
duration: 12.0
seed: 3
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: linear
    position: [-6.0, 0.0, 1.5]
    yaw_deg: 0
    velocity: [0.5, 0.0, 0.0]
world:
  walls:
    - {name: left,  from: [-8, 3.0],  to: [14, 3.0]}
    - {name: right, from: [-8, -3.0], to: [14, -3.0]}
    - {name: end,   from: [14, -3.0], to: [14, 3.0]}
  points:
    - {type: walls, count: 300}
    - {type: ground, count: 100, min: [-7, -2.8], max: [13.5, 2.8]}
  objects:
    - name: companion
      shape: box
      size: [0.3, 0.5]
      height: 1.7
      position: [-2.0, 1.5]
      features: 30
      behaviour: {type: constant_velocity, velocity: [0.25, 0.0]}
    - name: crosser
      shape: box
      size: [0.3, 0.5]
      height: 1.7
      position: [6.0, -2.5]
      features: 30
      behaviour: {type: constant_velocity, velocity: [0.0, 0.4]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 30
  occlusion: true
  pixel_sigma_px: 1.0
estimator:
  type: monoslambot
  prior: {inverse_depth_mean: 0.15, inverse_depth_sigma: 0.075}
  process_noise: {linear_acc: 0.05, angular_acc: 0.05}
  classifier: {alpha: 0.01, min_parallax_deg: 2.0, max_frames: 200}
  trackers:
    ego_motion: known_camera
    prior: {inverse_depth_mean: 0.15, inverse_depth_sigma: 0.075, sigma_velocity: 0.5}
