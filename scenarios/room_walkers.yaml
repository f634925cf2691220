# room_walkers: the room of room_static with three people walking (box footprints 0.5 m x
# 0.3 m, 1.7 m tall, 30 features each): one at constant velocity, one on a waypoint loop,
# one on a random walk. The camera walks a smooth loop through the room with hand-shake.
# For: MonoSLAM with and without moving-feature classification (MonoSLAMBOT: override
# estimator.type=monoslambot, or oracle for the truth labels), classifier
# recall and precision; the default scenario of tools/demo. Its static part alone is
# consistent (20 runs of 20 s with the walkers' features removed: 0.94 of frames in band);
# with the walkers' features mapped as if static, MonoSLAM fails (pose ANEES in the
# hundreds): the case the classifier exists for (docs/results.md).
name: room_walkers
duration: 20.0
seed: 7
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: waypoints
    waypoints:
      - {t: 0,  position: [-2.5, -1.5, 1.5], yaw_deg: 30}
      - {t: 5,  position: [-0.5, -2.0, 1.5], yaw_deg: 60}
      - {t: 10, position: [1.5, -1.2, 1.5],  yaw_deg: 120}
      - {t: 15, position: [1.0, 0.5, 1.5],   yaw_deg: 180, pitch_deg: -5}
      - {t: 20, position: [-1.0, 0.8, 1.5],  yaw_deg: 240}
  jitter:
    translation_mm: 1.5
    rotation_deg: 0.3
    band_hz: [0.5, 5]
world:
  # A known target in view at the start (camera at (-2.5, -1.5) looking 30 deg left of +x):
  # four floor points 3.4-4.3 m away, three on the north wall and three on the east wall,
  # 4.9-6.5 m away, so that it spans depth and fixes frame and scale.
  target:
    points: [[0.3, 0.5, 0.0], [1.1, -0.8, 0.0], [0.2, 1.2, 0.0], [1.2, -0.3, 0.0],
             [0.6, 2.95, 1.9], [1.1, 2.95, 0.8], [2.4, 2.95, 1.7],
             [3.95, -0.8, 1.5], [3.95, 0.0, 2.4], [3.95, -0.6, 1.0]]
    sigma_mm: 1.0
  walls:
    - {name: south, from: [-4, -3], to: [4, -3]}
    - {name: east,  from: [4, -3],  to: [4, 3]}
    - {name: north, from: [4, 3],   to: [-4, 3]}
    - {name: west,  from: [-4, 3],  to: [-4, -3]}
  obstacles:
    - {name: table, shape: box, size: [1.2, 0.8], height: 0.75, position: [2.8, 1.8], yaw_deg: 20}
    - {name: pillar, shape: circle, radius: 0.25, height: 2.5, position: [-2.8, 1.5]}
  points:
    - {type: walls, count: 240}
    - {type: obstacles, count: 40}
    - {type: ground, count: 80, min: [-3.8, -2.8], max: [3.8, 2.8]}
  objects:
    - name: walker_straight
      shape: box
      size: [0.3, 0.5]
      height: 1.7
      position: [-1.0, 2.2]
      features: 30
      behaviour: {type: constant_velocity, velocity: [0.6, 0.0]}
    - name: walker_loop
      shape: box
      size: [0.3, 0.5]
      height: 1.7
      position: [2.5, -1.5]
      features: 30
      behaviour:
        type: waypoints
        points: [[2.5, 1.0], [0.5, 1.5], [0.0, -0.5]]
        speed: 0.8
        loop: true
    - name: walker_random
      shape: circle
      radius: 0.25
      height: 1.7
      position: [0.5, 0.0]
      features: 30
      behaviour: {type: random_walk, speed: 0.7, heading_noise_deg: 40}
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
  # Features are first seen 3-8 m away: mean inverse depth about 0.2, 2 sigma reaching 0.
  prior: {inverse_depth_mean: 0.2, inverse_depth_sigma: 0.1}
  # The RMS of the true acceleration (truth_cam_rates.csv): 0.71 m/s^2 per axis for the
  # centre and 2.4 rad/s^2 for the rotation, mostly the 1.5 mm / 0.3 deg hand-shake.
  process_noise: {linear_acc: 0.7, angular_acc: 2.4}
  max_new_per_frame: 1
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
  # Used by --set estimator.type=monoslambot (docs/classification.md; docs/results.md has the
  # comparison): rays 0.3 m of camera travel apart, because a walker's own motion turns its
  # rays as fast as the camera's does and rays taken after little travel nearly meet;
  # alpha 0.001, as the scene has six times more static features than moving ones; a
  # consistency watch on mapped features (the mean innovation over 8 frames at 0.99: a
  # feature that starts to misbehave is suspended from the map and classified again; 20 runs
  # gave 0.75 of frames in band with it, 0.63 with 15 frames at 0.999).
  # Used with trackers (monoslambot, oracle): an IMM of two constant-velocity modes
  # (docs/bot.md, section 16). Quiet: 0.1 m/s^2, the tracker's default. Manoeuvre: 3 m/s^2 per
  # step, the level of the walkers' own manoeuvres: the loop walker's corners change its
  # velocity by 5.6 (m/s)^2 per 8.8 s loop, 0.32 m^2/s^3 per axis, sqrt(0.32 * 30) = 3.1;
  # the random walk's heading diffusion at 0.7 m/s, 40 deg/sqrt(s), 0.24 m^2/s^3 across its
  # path, sqrt(0.24 * 30) = 2.7. Both modes last 3 s on average (a corner every 2.8 s). With
  # the single model of 0.1 the trackers were at ANEES ~2800 (docs/bot.md, section 17).
  trackers:
    modes:
      - {sigma_acc: 0.1, sigma_acc_vertical: 0.1, sojourn_s: 3}
      - {sigma_acc: 3.0, sigma_acc_vertical: 3.0, sojourn_s: 3}
  classifier:
    alpha: 0.001
    min_baseline: 0.3
    consistency_window: 8
    consistency_probability: 0.99
