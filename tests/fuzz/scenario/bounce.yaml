# bounce: four boxes and balls bouncing elastically inside a closed pen, watched by a camera
# on a straight dolly with hand-shake. For: Box2D behaviour and collision tests, occlusion
# by moving solids, classification with objects that change direction.
name: bounce
duration: 10.0
seed: 11
camera:
  intrinsics: {fx: 450, fy: 450, cx: 319.5, cy: 239.5, width: 640, height: 480}
  frame_rate: 30
  trajectory:
    type: linear
    position: [-4.5, -1.0, 1.8]
    look_at: [0, 0, 0.3]
    velocity: [0.0, 0.2, 0.0]
  jitter:
    translation_mm: 1.0
    rotation_deg: 0.2
    band_hz: [1, 6]
world:
  walls:
    - {from: [-3, -3], to: [3, -3], height: 0.5}
    - {from: [3, -3],  to: [3, 3],  height: 0.5}
    - {from: [3, 3],   to: [-3, 3], height: 0.5}
    - {from: [-3, 3],  to: [-3, -3], height: 0.5}
  points:
    - {type: walls, count: 120}
    - {type: ground, count: 150, min: [-2.9, -2.9], max: [2.9, 2.9]}
  objects:
    - {name: box_a, shape: box, size: [0.6, 0.4], height: 0.6, position: [-1.5, 0.5], features: 20, behaviour: {type: bounce, velocity: [1.2, 0.7]}}
    - {name: box_b, shape: box, size: [0.5, 0.5], height: 0.4, position: [1.0, -1.0], features: 20, behaviour: {type: bounce, velocity: [-0.8, 1.1]}}
    - {name: ball_a, shape: circle, radius: 0.3, height: 0.6, position: [0.5, 1.5], features: 20, behaviour: {type: bounce, velocity: [1.0, -1.3]}}
    - {name: ball_b, shape: circle, radius: 0.2, height: 0.4, position: [-0.5, -2.0], features: 20, behaviour: {type: bounce, velocity: [-1.4, 0.4]}}
sensor:
  type: projection
  margin_px: 2
  min_depth: 0.2
  max_depth: 20
  occlusion: true
  pixel_sigma_px: 1.0
  dropout: 0.05
  outlier_rate: 0.02
