# The Xvfb end-to-end test of occ view (tests/cli/viewer.cmake): the window is driven by this
# script, and its --no-hud screenshot of the last frame must match the snapshot occ play writes of
# the same view. Follows a link (a zoom-blend transition), waits it out, looks and zooms.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [320, 180]
fps: 30
quality: balanced
steps:
  - follow: to-study
  - expect: {node: study, in_transition: true}
  - wait: 0.8
  - look: {yaw: -30, pitch: 5, duration: 0.3}
  - zoom: {fov: 70}
  - expect: {node: study, in_transition: false, yaw: [-30.1, -29.9], pitch: [4.9, 5.1], fov: [69.9, 70.1]}
  - snapshot: view.png
