occ_script: 1
tour: tour.yaml
size: [1e400, .nan]
fps: .inf
steps:
  - look: {yaw: .nan, pitch: .inf, duration: -.inf}
  - wait: 1e400
  - zoom: {fov: .nan}
  - expect_pixel: {at: [0, 0], rgb: [.nan, .inf, 1e400], tolerance: .nan}
