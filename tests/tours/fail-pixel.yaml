# Must fail (exit 1): the hall's floor is not pure red.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [160, 90]
quality: fast
steps:
  - look: {pitch: -80}
  - expect_pixel: {at: [80, 45], rgb: [1, 0, 0], tolerance: 0.01}
