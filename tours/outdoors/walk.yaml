# The outdoor tour's walk: courtyard -> city -> forest -> courtyard by the link hotspots, and
# back the other way, asserting each arrival's node and view (the links' target_view).
#   build/occ play tours/outdoors/walk.yaml --out out/outdoors --contact-sheet out/outdoors/contact-sheet.png
occ_script: 1
tour: tour.yaml
size: [640, 360]
fps: 30
quality: balanced
steps:
  - expect: {node: courtyard, yaw: [-10.5, -9.5], in_transition: false, visible: [to-city, garage]}
  - snapshot: courtyard.png
  - look: {yaw: -150, pitch: -35, duration: 0.5}
  - click: [320, 180]
  - expect: {selected: dog}

  - follow: to-city
  - wait: 0.6
  - expect: {node: city, yaw: [-0.5, 0.5], pitch: [-0.5, 0.5], in_transition: false}
  - snapshot: city.png
  - look: {yaw: 17, pitch: 30, duration: 0.5}
  - expect: {visible: [crane]}
  - follow: to-forest
  - record: {duration: 0.6, to: frames/to-forest-%03d.png}
  - expect: {node: forest, yaw: [-15.5, -14.5], pitch: [-5.5, -4.5], in_transition: false}
  - snapshot: forest.png

  - follow: to-courtyard
  - wait: 0.6
  - expect: {node: courtyard, yaw: [-10.5, -9.5], in_transition: false}
  # The other way round: courtyard -> forest (a zoom-blend of 0.8 s) -> city -> courtyard.
  - follow: to-forest
  - wait: 0.5
  - expect: {node: forest, in_transition: true}
  - wait: 0.4
  - expect: {node: forest, yaw: [-15.5, -14.5], in_transition: false}
  - follow: to-city
  - wait: 0.6
  - expect: {node: city, yaw: [-0.5, 0.5], in_transition: false}
  - follow: to-courtyard
  - wait: 0.6
  - expect: {node: courtyard, yaw: [-10.5, -9.5], in_transition: false}
