# corridor_loop: a 3 m wide corridor around a 29 m x 19 m block, walked once round at
# 1 m/s by a hand-held camera looking along it (centre line 104.6 m, a rounded rectangle of
# half-sides 16 m x 11 m, corners of 2 m radius), 110 s so that the camera passes its start
# again, with a few thousand static points on the walls and the floor. For: MonoSLAM in
# bounded local maps and their global map (estimator.local_maps, docs/localmaps.md), whose
# per-frame cost stays flat where one full EKF's grows with the map (tools/bench/
# bench_localmaps.cpp). The estimator section runs map joining with 100 features per local
# map; `--set estimator.local_maps.method=base_frames` gives the other global map, and
# removing the section (a scenario copy) the one full EKF. Measured (docs/localmaps.md sec. 8):
# looking along the corridor MonoSLAM drifts in scale; over the first 40 s one full EKF (400
# features) reaches 0.33 m position RMSE, the local maps 4.5 m.
name: corridor_loop
duration: 110.0
seed: 1
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: waypoints
    # A key every 0.5 s along the centre line at 1 m/s to 116 s (past the end, so that the
    # natural spline's end conditions stay out of the run), yaw along the corridor.
    waypoints:
      - {t: 0.0, position: [0.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 0.5, position: [0.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 1.0, position: [1.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 1.5, position: [1.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 2.0, position: [2.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 2.5, position: [2.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 3.0, position: [3.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 3.5, position: [3.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 4.0, position: [4.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 4.5, position: [4.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 5.0, position: [5.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 5.5, position: [5.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 6.0, position: [6.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 6.5, position: [6.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 7.0, position: [7.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 7.5, position: [7.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 8.0, position: [8.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 8.5, position: [8.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 9.0, position: [9.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 9.5, position: [9.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 10.0, position: [10.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 10.5, position: [10.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 11.0, position: [11.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 11.5, position: [11.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 12.0, position: [12.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 12.5, position: [12.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 13.0, position: [13.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 13.5, position: [13.500, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 14.0, position: [14.000, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 14.5, position: [14.495, -10.938, 1.5], yaw_deg: 14.324}
      - {t: 15.0, position: [14.959, -10.755, 1.5], yaw_deg: 28.648}
      - {t: 15.5, position: [15.363, -10.463, 1.5], yaw_deg: 42.972}
      - {t: 16.0, position: [15.683, -10.081, 1.5], yaw_deg: 57.296}
      - {t: 16.5, position: [15.898, -9.631, 1.5], yaw_deg: 71.620}
      - {t: 17.0, position: [15.995, -9.141, 1.5], yaw_deg: 85.944}
      - {t: 17.5, position: [16.000, -8.642, 1.5], yaw_deg: 90.000}
      - {t: 18.0, position: [16.000, -8.142, 1.5], yaw_deg: 90.000}
      - {t: 18.5, position: [16.000, -7.642, 1.5], yaw_deg: 90.000}
      - {t: 19.0, position: [16.000, -7.142, 1.5], yaw_deg: 90.000}
      - {t: 19.5, position: [16.000, -6.642, 1.5], yaw_deg: 90.000}
      - {t: 20.0, position: [16.000, -6.142, 1.5], yaw_deg: 90.000}
      - {t: 20.5, position: [16.000, -5.642, 1.5], yaw_deg: 90.000}
      - {t: 21.0, position: [16.000, -5.142, 1.5], yaw_deg: 90.000}
      - {t: 21.5, position: [16.000, -4.642, 1.5], yaw_deg: 90.000}
      - {t: 22.0, position: [16.000, -4.142, 1.5], yaw_deg: 90.000}
      - {t: 22.5, position: [16.000, -3.642, 1.5], yaw_deg: 90.000}
      - {t: 23.0, position: [16.000, -3.142, 1.5], yaw_deg: 90.000}
      - {t: 23.5, position: [16.000, -2.642, 1.5], yaw_deg: 90.000}
      - {t: 24.0, position: [16.000, -2.142, 1.5], yaw_deg: 90.000}
      - {t: 24.5, position: [16.000, -1.642, 1.5], yaw_deg: 90.000}
      - {t: 25.0, position: [16.000, -1.142, 1.5], yaw_deg: 90.000}
      - {t: 25.5, position: [16.000, -0.642, 1.5], yaw_deg: 90.000}
      - {t: 26.0, position: [16.000, -0.142, 1.5], yaw_deg: 90.000}
      - {t: 26.5, position: [16.000, 0.358, 1.5], yaw_deg: 90.000}
      - {t: 27.0, position: [16.000, 0.858, 1.5], yaw_deg: 90.000}
      - {t: 27.5, position: [16.000, 1.358, 1.5], yaw_deg: 90.000}
      - {t: 28.0, position: [16.000, 1.858, 1.5], yaw_deg: 90.000}
      - {t: 28.5, position: [16.000, 2.358, 1.5], yaw_deg: 90.000}
      - {t: 29.0, position: [16.000, 2.858, 1.5], yaw_deg: 90.000}
      - {t: 29.5, position: [16.000, 3.358, 1.5], yaw_deg: 90.000}
      - {t: 30.0, position: [16.000, 3.858, 1.5], yaw_deg: 90.000}
      - {t: 30.5, position: [16.000, 4.358, 1.5], yaw_deg: 90.000}
      - {t: 31.0, position: [16.000, 4.858, 1.5], yaw_deg: 90.000}
      - {t: 31.5, position: [16.000, 5.358, 1.5], yaw_deg: 90.000}
      - {t: 32.0, position: [16.000, 5.858, 1.5], yaw_deg: 90.000}
      - {t: 32.5, position: [16.000, 6.358, 1.5], yaw_deg: 90.000}
      - {t: 33.0, position: [16.000, 6.858, 1.5], yaw_deg: 90.000}
      - {t: 33.5, position: [16.000, 7.358, 1.5], yaw_deg: 90.000}
      - {t: 34.0, position: [16.000, 7.858, 1.5], yaw_deg: 90.000}
      - {t: 34.5, position: [16.000, 8.358, 1.5], yaw_deg: 90.000}
      - {t: 35.0, position: [16.000, 8.858, 1.5], yaw_deg: 90.000}
      - {t: 35.5, position: [15.968, 9.356, 1.5], yaw_deg: 100.268}
      - {t: 36.0, position: [15.819, 9.832, 1.5], yaw_deg: 114.592}
      - {t: 36.5, position: [15.556, 10.256, 1.5], yaw_deg: 128.916}
      - {t: 37.0, position: [15.197, 10.602, 1.5], yaw_deg: 143.239}
      - {t: 37.5, position: [14.763, 10.849, 1.5], yaw_deg: 157.563}
      - {t: 38.0, position: [14.282, 10.980, 1.5], yaw_deg: 171.887}
      - {t: 38.5, position: [13.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 39.0, position: [13.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 39.5, position: [12.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 40.0, position: [12.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 40.5, position: [11.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 41.0, position: [11.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 41.5, position: [10.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 42.0, position: [10.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 42.5, position: [9.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 43.0, position: [9.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 43.5, position: [8.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 44.0, position: [8.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 44.5, position: [7.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 45.0, position: [7.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 45.5, position: [6.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 46.0, position: [6.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 46.5, position: [5.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 47.0, position: [5.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 47.5, position: [4.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 48.0, position: [4.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 48.5, position: [3.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 49.0, position: [3.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 49.5, position: [2.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 50.0, position: [2.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 50.5, position: [1.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 51.0, position: [1.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 51.5, position: [0.783, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 52.0, position: [0.283, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 52.5, position: [-0.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 53.0, position: [-0.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 53.5, position: [-1.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 54.0, position: [-1.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 54.5, position: [-2.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 55.0, position: [-2.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 55.5, position: [-3.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 56.0, position: [-3.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 56.5, position: [-4.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 57.0, position: [-4.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 57.5, position: [-5.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 58.0, position: [-5.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 58.5, position: [-6.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 59.0, position: [-6.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 59.5, position: [-7.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 60.0, position: [-7.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 60.5, position: [-8.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 61.0, position: [-8.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 61.5, position: [-9.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 62.0, position: [-9.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 62.5, position: [-10.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 63.0, position: [-10.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 63.5, position: [-11.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 64.0, position: [-11.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 64.5, position: [-12.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 65.0, position: [-12.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 65.5, position: [-13.217, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 66.0, position: [-13.717, 11.000, 1.5], yaw_deg: 180.000}
      - {t: 66.5, position: [-14.216, 10.988, 1.5], yaw_deg: 186.211}
      - {t: 67.0, position: [-14.702, 10.873, 1.5], yaw_deg: 200.535}
      - {t: 67.5, position: [-15.143, 10.641, 1.5], yaw_deg: 214.859}
      - {t: 68.0, position: [-15.514, 10.307, 1.5], yaw_deg: 229.183}
      - {t: 68.5, position: [-15.790, 9.892, 1.5], yaw_deg: 243.507}
      - {t: 69.0, position: [-15.955, 9.422, 1.5], yaw_deg: 257.831}
      - {t: 69.5, position: [-16.000, 8.925, 1.5], yaw_deg: 270.000}
      - {t: 70.0, position: [-16.000, 8.425, 1.5], yaw_deg: 270.000}
      - {t: 70.5, position: [-16.000, 7.925, 1.5], yaw_deg: 270.000}
      - {t: 71.0, position: [-16.000, 7.425, 1.5], yaw_deg: 270.000}
      - {t: 71.5, position: [-16.000, 6.925, 1.5], yaw_deg: 270.000}
      - {t: 72.0, position: [-16.000, 6.425, 1.5], yaw_deg: 270.000}
      - {t: 72.5, position: [-16.000, 5.925, 1.5], yaw_deg: 270.000}
      - {t: 73.0, position: [-16.000, 5.425, 1.5], yaw_deg: 270.000}
      - {t: 73.5, position: [-16.000, 4.925, 1.5], yaw_deg: 270.000}
      - {t: 74.0, position: [-16.000, 4.425, 1.5], yaw_deg: 270.000}
      - {t: 74.5, position: [-16.000, 3.925, 1.5], yaw_deg: 270.000}
      - {t: 75.0, position: [-16.000, 3.425, 1.5], yaw_deg: 270.000}
      - {t: 75.5, position: [-16.000, 2.925, 1.5], yaw_deg: 270.000}
      - {t: 76.0, position: [-16.000, 2.425, 1.5], yaw_deg: 270.000}
      - {t: 76.5, position: [-16.000, 1.925, 1.5], yaw_deg: 270.000}
      - {t: 77.0, position: [-16.000, 1.425, 1.5], yaw_deg: 270.000}
      - {t: 77.5, position: [-16.000, 0.925, 1.5], yaw_deg: 270.000}
      - {t: 78.0, position: [-16.000, 0.425, 1.5], yaw_deg: 270.000}
      - {t: 78.5, position: [-16.000, -0.075, 1.5], yaw_deg: 270.000}
      - {t: 79.0, position: [-16.000, -0.575, 1.5], yaw_deg: 270.000}
      - {t: 79.5, position: [-16.000, -1.075, 1.5], yaw_deg: 270.000}
      - {t: 80.0, position: [-16.000, -1.575, 1.5], yaw_deg: 270.000}
      - {t: 80.5, position: [-16.000, -2.075, 1.5], yaw_deg: 270.000}
      - {t: 81.0, position: [-16.000, -2.575, 1.5], yaw_deg: 270.000}
      - {t: 81.5, position: [-16.000, -3.075, 1.5], yaw_deg: 270.000}
      - {t: 82.0, position: [-16.000, -3.575, 1.5], yaw_deg: 270.000}
      - {t: 82.5, position: [-16.000, -4.075, 1.5], yaw_deg: 270.000}
      - {t: 83.0, position: [-16.000, -4.575, 1.5], yaw_deg: 270.000}
      - {t: 83.5, position: [-16.000, -5.075, 1.5], yaw_deg: 270.000}
      - {t: 84.0, position: [-16.000, -5.575, 1.5], yaw_deg: 270.000}
      - {t: 84.5, position: [-16.000, -6.075, 1.5], yaw_deg: 270.000}
      - {t: 85.0, position: [-16.000, -6.575, 1.5], yaw_deg: 270.000}
      - {t: 85.5, position: [-16.000, -7.075, 1.5], yaw_deg: 270.000}
      - {t: 86.0, position: [-16.000, -7.575, 1.5], yaw_deg: 270.000}
      - {t: 86.5, position: [-16.000, -8.075, 1.5], yaw_deg: 270.000}
      - {t: 87.0, position: [-16.000, -8.575, 1.5], yaw_deg: 270.000}
      - {t: 87.5, position: [-15.999, -9.075, 1.5], yaw_deg: 272.155}
      - {t: 88.0, position: [-15.918, -9.567, 1.5], yaw_deg: 286.479}
      - {t: 88.5, position: [-15.718, -10.024, 1.5], yaw_deg: 300.803}
      - {t: 89.0, position: [-15.411, -10.417, 1.5], yaw_deg: 315.127}
      - {t: 89.5, position: [-15.017, -10.722, 1.5], yaw_deg: 329.451}
      - {t: 90.0, position: [-14.559, -10.920, 1.5], yaw_deg: 343.775}
      - {t: 90.5, position: [-14.066, -10.999, 1.5], yaw_deg: 358.099}
      - {t: 91.0, position: [-13.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 91.5, position: [-13.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 92.0, position: [-12.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 92.5, position: [-12.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 93.0, position: [-11.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 93.5, position: [-11.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 94.0, position: [-10.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 94.5, position: [-10.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 95.0, position: [-9.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 95.5, position: [-9.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 96.0, position: [-8.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 96.5, position: [-8.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 97.0, position: [-7.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 97.5, position: [-7.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 98.0, position: [-6.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 98.5, position: [-6.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 99.0, position: [-5.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 99.5, position: [-5.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 100.0, position: [-4.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 100.5, position: [-4.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 101.0, position: [-3.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 101.5, position: [-3.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 102.0, position: [-2.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 102.5, position: [-2.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 103.0, position: [-1.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 103.5, position: [-1.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 104.0, position: [-0.566, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 104.5, position: [-0.066, -11.000, 1.5], yaw_deg: 360.000}
      - {t: 105.0, position: [0.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 105.5, position: [0.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 106.0, position: [1.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 106.5, position: [1.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 107.0, position: [2.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 107.5, position: [2.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 108.0, position: [3.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 108.5, position: [3.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 109.0, position: [4.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 109.5, position: [4.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 110.0, position: [5.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 110.5, position: [5.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 111.0, position: [6.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 111.5, position: [6.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 112.0, position: [7.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 112.5, position: [7.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 113.0, position: [8.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 113.5, position: [8.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 114.0, position: [9.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 114.5, position: [9.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 115.0, position: [10.434, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 115.5, position: [10.934, -11.000, 1.5], yaw_deg: 0.000}
      - {t: 116.0, position: [11.434, -11.000, 1.5], yaw_deg: 0.000}
  jitter:
    translation_mm: 0.3
    rotation_deg: 0.05
    band_hz: [0.5, 5]
world:
  # The known target ahead of the camera at the start: four points on the floor and four on
  # the two side walls, spanning depth (docs/monoslam.md, "Gauge").
  target:
    points: [[4.0, -11.8, 0.0], [4.0, -10.2, 0.0], [5.5, -11.9, 0.0], [5.5, -10.1, 0.0],
             [5.0, -12.4, 1.0], [5.0, -12.4, 2.2], [5.0, -9.6, 1.0], [5.0, -9.6, 2.2]]
    sigma_mm: 1.0
  walls:
    # The outer wall and the block bound the corridor (walls 0.1 m thick, centred on these
    # lines): 3.1 m between the faces, y = -12.55 .. -9.45 on the first straight.
    - {name: outer_south, from: [-17.6, -12.6], to: [17.6, -12.6], height: 3.0}
    - {name: outer_east,  from: [17.6, -12.6],  to: [17.6, 12.6], height: 3.0}
    - {name: outer_north, from: [17.6, 12.6],   to: [-17.6, 12.6], height: 3.0}
    - {name: outer_west,  from: [-17.6, 12.6],  to: [-17.6, -12.6], height: 3.0}
    - {name: block_south, from: [-14.4, -9.4],  to: [14.4, -9.4], height: 3.0}
    - {name: block_east,  from: [14.4, -9.4],   to: [14.4, 9.4], height: 3.0}
    - {name: block_north, from: [14.4, 9.4],    to: [-14.4, 9.4], height: 3.0}
    - {name: block_west,  from: [-14.4, 9.4],   to: [-14.4, -9.4], height: 3.0}
  points:
    - {type: walls, count: 4000}
    - {type: ground, count: 1500, min: [-17.5, -12.5], max: [17.5, 12.5]}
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
  process_noise: {linear_acc: 0.3, angular_acc: 0.5}
  max_new_per_frame: 2
  initial: {sigma_velocity: 0.01, sigma_angular_velocity_deg: 0.5}
  local_maps: {method: joined, max_features: 100}
