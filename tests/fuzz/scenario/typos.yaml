# A scenario with mistakes, for the loader's file-level test.
duration: 5
camera:
  intrinsics: {fx: 500, fy: 500, cx: 319.5, cy: 239.5, width: 640, height: 480}
  trajectory:
    type: static
    position: [0, 0, 1.5]
  jitter:
    translation_m: 2
    rotation_deg: -1
world: {}
