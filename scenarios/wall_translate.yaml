# wall_translate: the camera translates at constant velocity (0.3 m/s, no hand-shake) in
# front of one textured wall and the floor, with a known target of six points on the wall.
# The motion is exactly what the constant-velocity model assumes, so the process noise can be tiny and
# what remains is the map: the scene where the world-form inverse scaling point drifts from
# consistent within seconds while the anchored one and inverse depth do not.
# For: MonoSLAM landmark-parametrization comparisons (docs/results.md).
name: wall_translate
duration: 3.0
seed: 1
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory: {type: linear, position: [-1, 0, 1.2], yaw_deg: 90, velocity: [0.3, 0, 0]}
world:
  # Six points on the wall. (Until issue 17 the list also held four floor points, at depths 1
  # and 2 m, that this level camera at 1.2 m never sees: v = 840 and 540 px in a 480 px
  # image for the whole run; `slambot validate` now refuses a target out of view.)
  target:
    points: [[-0.5, 2.95, 0.8], [0.0, 2.95, 0.8], [0.5, 2.95, 0.8],
             [-0.5, 2.95, 1.5], [0.0, 2.95, 1.5], [0.5, 2.95, 1.5]]
    sigma_mm: 1.0
  walls:
    - {name: north, from: [4, 3], to: [-4, 3]}
  points:
    - {type: walls, count: 300}
    - {type: ground, count: 100, min: [-3.8, 0.3], max: [3.8, 2.9]}
sensor:
  type: projection
  pixel_sigma_px: 1.0
estimator:
  type: monoslam
  landmark: inverse_scaling
  prior: {inverse_depth_mean: 0.3, inverse_depth_sigma: 0.15}   # the wall is 1.8-3 m away
  process_noise: {linear_acc: 0.05, angular_acc: 0.05}          # the motion is exactly constant-velocity
  max_new_per_frame: 1
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
