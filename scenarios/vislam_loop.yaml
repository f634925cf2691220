# vislam_loop: a car-sized vehicle driving laps of a ring road around a city block, between
# building facades, at KITTI-like speed (8 m/s), frame rate (10 Hz) and camera (KITTI's
# intrinsics, a 0.54 m stereo baseline, 1.65 m above the road), with an IMU giving body
# velocities as the KITTI course data does (there at 10 Hz). For: the visual-inertial EKF on SE(3) (issue 20,
# docs/vislam.md): its consistency over Monte Carlo runs and dead reckoning beside it.
name: vislam_loop
duration: 40.0
seed: 1
camera:
  intrinsics: {fx: 718.856, fy: 718.856, cx: 607.193, cy: 185.216, width: 1241, height: 376}
  frame_rate: 10
  trajectory:
    type: waypoints
    # The centre line of the ring (a square of half-side 26 m, corners rounded to 8 m),
    # a key every 0.5 s at 8 m/s to 42 s (past the end, so that the natural spline's end
    # conditions stay out of the run), yaw along the road.
    waypoints:
      - {t: 0.0, position: [0.000, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 0.5, position: [4.000, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 1.0, position: [8.000, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 1.5, position: [12.000, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 2.0, position: [16.000, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 2.5, position: [19.979, -25.751, 1.65], yaw_deg: 14.324}
      - {t: 3.0, position: [23.453, -23.854, 1.65], yaw_deg: 42.972}
      - {t: 3.5, position: [25.592, -20.523, 1.65], yaw_deg: 71.620}
      - {t: 4.0, position: [26.000, -16.566, 1.65], yaw_deg: 90.000}
      - {t: 4.5, position: [26.000, -12.566, 1.65], yaw_deg: 90.000}
      - {t: 5.0, position: [26.000, -8.566, 1.65], yaw_deg: 90.000}
      - {t: 5.5, position: [26.000, -4.566, 1.65], yaw_deg: 90.000}
      - {t: 6.0, position: [26.000, -0.566, 1.65], yaw_deg: 90.000}
      - {t: 6.5, position: [26.000, 3.434, 1.65], yaw_deg: 90.000}
      - {t: 7.0, position: [26.000, 7.434, 1.65], yaw_deg: 90.000}
      - {t: 7.5, position: [26.000, 11.434, 1.65], yaw_deg: 90.000}
      - {t: 8.0, position: [26.000, 15.434, 1.65], yaw_deg: 90.000}
      - {t: 8.5, position: [25.872, 19.426, 1.65], yaw_deg: 100.268}
      - {t: 9.0, position: [24.225, 23.025, 1.65], yaw_deg: 128.916}
      - {t: 9.5, position: [21.053, 25.394, 1.65], yaw_deg: 157.563}
      - {t: 10.0, position: [17.133, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 10.5, position: [13.133, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 11.0, position: [9.133, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 11.5, position: [5.133, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 12.0, position: [1.133, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 12.5, position: [-2.867, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 13.0, position: [-6.867, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 13.5, position: [-10.867, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 14.0, position: [-14.867, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 14.5, position: [-18.866, 25.953, 1.65], yaw_deg: 186.211}
      - {t: 15.0, position: [-22.572, 24.564, 1.65], yaw_deg: 214.859}
      - {t: 15.5, position: [-25.160, 21.569, 1.65], yaw_deg: 243.507}
      - {t: 16.0, position: [-26.000, 17.699, 1.65], yaw_deg: 270.000}
      - {t: 16.5, position: [-26.000, 13.699, 1.65], yaw_deg: 270.000}
      - {t: 17.0, position: [-26.000, 9.699, 1.65], yaw_deg: 270.000}
      - {t: 17.5, position: [-26.000, 5.699, 1.65], yaw_deg: 270.000}
      - {t: 18.0, position: [-26.000, 1.699, 1.65], yaw_deg: 270.000}
      - {t: 18.5, position: [-26.000, -2.301, 1.65], yaw_deg: 270.000}
      - {t: 19.0, position: [-26.000, -6.301, 1.65], yaw_deg: 270.000}
      - {t: 19.5, position: [-26.000, -10.301, 1.65], yaw_deg: 270.000}
      - {t: 20.0, position: [-26.000, -14.301, 1.65], yaw_deg: 270.000}
      - {t: 20.5, position: [-25.994, -18.301, 1.65], yaw_deg: 272.155}
      - {t: 21.0, position: [-24.871, -22.097, 1.65], yaw_deg: 300.803}
      - {t: 21.5, position: [-22.066, -24.890, 1.65], yaw_deg: 329.451}
      - {t: 22.0, position: [-18.265, -25.996, 1.65], yaw_deg: 358.099}
      - {t: 22.5, position: [-14.265, -26.000, 1.65], yaw_deg: 360.000}
      - {t: 23.0, position: [-10.265, -26.000, 1.65], yaw_deg: 360.000}
      - {t: 23.5, position: [-6.265, -26.000, 1.65], yaw_deg: 360.000}
      - {t: 24.0, position: [-2.265, -26.000, 1.65], yaw_deg: 360.000}
      - {t: 24.5, position: [1.735, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 25.0, position: [5.735, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 25.5, position: [9.735, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 26.0, position: [13.735, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 26.5, position: [17.735, -26.000, 1.65], yaw_deg: 0.000}
      - {t: 27.0, position: [21.600, -25.144, 1.65], yaw_deg: 26.747}
      - {t: 27.5, position: [24.585, -22.543, 1.65], yaw_deg: 55.394}
      - {t: 28.0, position: [25.957, -18.830, 1.65], yaw_deg: 84.042}
      - {t: 28.5, position: [26.000, -14.832, 1.65], yaw_deg: 90.000}
      - {t: 29.0, position: [26.000, -10.832, 1.65], yaw_deg: 90.000}
      - {t: 29.5, position: [26.000, -6.832, 1.65], yaw_deg: 90.000}
      - {t: 30.0, position: [26.000, -2.832, 1.65], yaw_deg: 90.000}
      - {t: 30.5, position: [26.000, 1.168, 1.65], yaw_deg: 90.000}
      - {t: 31.0, position: [26.000, 5.168, 1.65], yaw_deg: 90.000}
      - {t: 31.5, position: [26.000, 9.168, 1.65], yaw_deg: 90.000}
      - {t: 32.0, position: [26.000, 13.168, 1.65], yaw_deg: 90.000}
      - {t: 32.5, position: [26.000, 17.168, 1.65], yaw_deg: 90.000}
      - {t: 33.0, position: [25.381, 21.086, 1.65], yaw_deg: 112.690}
      - {t: 33.5, position: [22.998, 24.247, 1.65], yaw_deg: 141.338}
      - {t: 34.0, position: [19.391, 25.878, 1.65], yaw_deg: 169.986}
      - {t: 34.5, position: [15.398, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 35.0, position: [11.398, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 35.5, position: [7.398, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 36.0, position: [3.398, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 36.5, position: [-0.602, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 37.0, position: [-4.602, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 37.5, position: [-8.602, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 38.0, position: [-12.602, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 38.5, position: [-16.602, 26.000, 1.65], yaw_deg: 180.000}
      - {t: 39.0, position: [-20.556, 25.581, 1.65], yaw_deg: 198.634}
      - {t: 39.5, position: [-23.878, 23.427, 1.65], yaw_deg: 227.282}
      - {t: 40.0, position: [-25.760, 19.945, 1.65], yaw_deg: 255.930}
      - {t: 40.5, position: [-26.000, 15.965, 1.65], yaw_deg: 270.000}
      - {t: 41.0, position: [-26.000, 11.965, 1.65], yaw_deg: 270.000}
      - {t: 41.5, position: [-26.000, 7.965, 1.65], yaw_deg: 270.000}
      - {t: 42.0, position: [-26.000, 3.965, 1.65], yaw_deg: 270.000}
  jitter:                  # engine vibration and road roughness
    translation_mm: 2
    rotation_deg: 0.05
    band_hz: [1, 4]
world:
  walls:                   # the block's facades and those across the road, 12 m high
    - {name: block_s, from: [-20, -20], to: [20, -20], height: 12}
    - {name: block_e, from: [20, -20], to: [20, 20], height: 12}
    - {name: block_n, from: [20, 20], to: [-20, 20], height: 12}
    - {name: block_w, from: [-20, 20], to: [-20, -20], height: 12}
    - {name: outer_s, from: [-32, -32], to: [32, -32], height: 12}
    - {name: outer_e, from: [32, -32], to: [32, 32], height: 12}
    - {name: outer_n, from: [32, 32], to: [-32, 32], height: 12}
    - {name: outer_w, from: [-32, 32], to: [-32, -32], height: 12}
  points:
    - {type: walls, count: 3000}
    - {type: ground, count: 400, min: [-31.5, -31.5], max: [31.5, 31.5]}
sensor:
  type: projection
  margin_px: 5
  min_depth: 1.0
  max_depth: 40
  occlusion: true
  pixel_sigma_px: 1.0
  stereo: {baseline: 0.54, min_disparity_px: 1.0}
sensors:
  # KITTI's OXTS unit sits behind and below the left camera, x forward, y left, z up. The
  # filter holds each velocity sample until the next (zero-order hold): at 10 Hz the hold error
  # in the corners (yaw rate rising to 1 rad/s) is far above the noise and dead reckoning's pose
  # NEES is 132; at 200 Hz it is 5.1 (one run, seed 1), so the synthetic study uses 200 Hz.
  - imu:
      output: velocity
      rate_hz: 200
      velocity_noise_density: 0.015
      gyro_noise_density: 1.0e-3
      gyro_random_walk: 0
      mount: {translation: [0.0, 0.9, -0.8], rotation_deg: [69.2820323, -69.2820323, 69.2820323]}
estimator:
  type: vislam
  vislam:
    mode: slam
    # The right-invariant error (docs/vislam.md, "Error forms"): with the body form the map's
    # turnover (landmarks leave after 10 frames unseen) makes SLAM's pose NEES 486 on run 0.
    error_form: invariant
    # Anchored inverse depth: XYZ landmarks 20-40 m away are far from Gaussian (depth sd 10-15 %)
    # and made SLAM overconfident (pose ANEES 8.36, 18 % of frames in band over 20 runs); with
    # them and the trapezoidal twist, 6.96 and 71 % (docs/vislam.md, "Anchored inverse-depth landmarks").
    landmarks: anchored_inverse_depth
    twist_integration: trapezoid
    max_landmarks: 200
    drop_after_frames: 10
    grid: [16, 8]
    # Above the sensor's own 40 m (+ noise): a cut on the *measured* disparity at the depth where
    # the sensor stops keeps the points whose noise made them look nearer and drops the others,
    # a selection bias (50 runs at 40 m: 93.0 % / 82.8 % of frames in band at seeds 1 / 2; at
    # 100 m: 99.8 % / 99.8 %; docs/vislam.md).
    max_depth: 100
  # The prior of the IMU pose at t = 0 (the filter's gauge).
  initial: {sigma_position_mm: 1, sigma_orientation_deg: 0.05}
