# Every section of the scenario format, used by tests/sim/test_scenario_loader.cpp
# (it checks the values below after unit conversion: change both together).
name: full_valid_example
description: A camera walking past two walls, a pillar and two moving objects.
duration: 12.5
seed: 42
camera:
  intrinsics: {fx: 520, fy: 510, cx: 320, cy: 240, width: 640, height: 480}
  frame_rate: 20
  trajectory:
    type: waypoints
    waypoints:
      - {t: 0, position: [0, 0, 1.5], yaw_deg: 0, pitch_deg: -10}
      - {t: 6, position: [3, 1, 1.6], yaw_deg: 90, roll_deg: 5}
      - {t: 12.5, position: [6, 0, 1.5], yaw_deg: 180}
  jitter:
    translation_mm: 1.5
    rotation_deg: 0.2
    band_hz: [1, 8]
    components: 32
world:
  points:
    - type: explicit
      points: [[1, 2, 3], [4, 5, 6]]
    - type: walls
      count: 200
    - type: obstacles
      count: 50
    - type: ground
      count: 100
      min: [-5, -5]
      max: [5, 5]
    - type: volume
      count: 30
      min: [-1, -1, 0]
      max: [1, 1, 2]
  walls:
    - {name: north, from: [-5, 5], to: [5, 5], height: 3, thickness: 0.2}
    - {from: [-5, -5], to: [5, -5]}
  obstacles:
    - {name: pillar, shape: circle, radius: 0.4, height: 2, position: [2, 2]}
    - {shape: box, size: [1, 0.5], height: 0.8, position: [-2, 1], yaw_deg: 30}
  objects:
    - name: cart
      shape: box
      size: [0.8, 0.5]
      height: 1.2
      position: [1, -2]
      yaw_deg: 90
      features: 30
      fixed_rotation: false
      density: 20
      behaviour: {type: waypoints, points: [[1, -2], [4, -2], [4, 2]], speed: 0.7, loop: false}
    - name: walker
      shape: circle
      radius: 0.25
      position: [-3, 0]
      behaviour: {type: random_walk, speed: 0.5, heading_noise_deg: 45}
  physics: {substeps: 4, velocity_iterations: 6, position_iterations: 2}
sensor:
  type: projection
  margin_px: 4
  min_depth: 0.2
  max_depth: 30
  occlusion: false
  pixel_sigma_px: 0.5
  dropout: 0.1
  outlier_rate: 0.02
