# straight: the camera moves at constant velocity on a straight line down a corridor, with
# no hand-shake, while one object moves at constant velocity: the classic unobservable case
# of bearing-only tracking (a constant-velocity observer cannot tell a target's range).
# For: the observability study; override camera.jitter.translation_mm to make it observable.
name: straight
duration: 15.0
seed: 5
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: linear
    position: [-6.0, 0.0, 1.5]
    yaw_deg: 0
    velocity: [0.5, 0.0, 0.0]
world:
  fixed_map: true     # the same feature points in every run (per-feature statistics)
  walls:
    - {name: left,  from: [-8, 2.5],  to: [12, 2.5]}
    - {name: right, from: [-8, -2.5], to: [12, -2.5]}
    - {name: end,   from: [12, -2.5], to: [12, 2.5]}
  points:
    - {type: walls, count: 300}
    - {type: ground, count: 100, min: [-7, -2.3], max: [11.5, 2.3]}
  objects:
    - name: target
      shape: circle
      radius: 0.2
      height: 1.6
      position: [4.0, -2.0]
      features: 20
      behaviour: {type: constant_velocity, velocity: [0.2, 0.25]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 0.2
  max_depth: 30
  occlusion: true
  pixel_sigma_px: 0.5
estimator:
  type: bot
  trackers:
    ego_motion: known_camera
    init: truth_sampled
    # The target starts about 10 m ahead (w about 0.1) and moves at 0.32 m/s.
    prior: {inverse_depth_mean: 0.1, inverse_depth_sigma: 0.05, sigma_velocity: 0.5}
    # The target moves at exactly constant velocity: process noise above its (zero)
    # acceleration makes the best-determined directions conservative (0.02 m/s^2 gave ANEES
    # 3.1 of 6 in handshake); 1e-5 is "none" while keeping Q positive (docs/bot.md).
    sigma_acc: 1.0e-5
#set world.objects.0.behaviour.speed=abc
#set world.objects[99999999999999999999].behaviour.speed=1
#set duration=1e10
#set =
#set camera.trajectory.waypoints[3]=[1, 2, 3]
