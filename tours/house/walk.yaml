# The house tour's walk: every node, reached by its link hotspots, with where each arrival must
# look. Arrival yaws are the directions of travel between the scene's viewpoints (tour.yaml
# gives the nodes their positions), e.g. hall (6, -2) -> study (2, -1.5): atan2(-4, -0.5) = -97.1.
# The README's main command plays it:
#   build/occ play tours/house/walk.yaml --out out/house --contact-sheet out/house/contact-sheet.png
occ_script: 1
tour: tour.yaml
size: [640, 360]
fps: 30
quality: balanced
steps:
  - expect: {node: hall, yaw: [-0.5, 0.5], in_transition: false, visible: [to-living]}
  - snapshot: hall.png
  # The vase on the console table: an info hotspot, selected by a click at the centre.
  - look: {yaw: 60.3, pitch: -16.6, duration: 0.5}
  - expect: {visible: [vase]}
  - click: [320, 180]
  - expect: {selected: vase, node: hall}

  - follow: to-study
  - record: {duration: 0.6, to: frames/to-study-%03d.png}
  - expect: {node: study, yaw: [-100, -94], in_transition: false}
  - snapshot: study.png
  - follow: to-hall
  - wait: 0.7
  - expect: {node: hall, yaw: [80, 86], in_transition: false}

  - follow: to-bedroom
  - wait: 0.7
  - expect: {node: bedroom, yaw: [98, 104], in_transition: false}
  - snapshot: bedroom.png
  - follow: to-hall
  - wait: 0.7
  - expect: {node: hall, yaw: [-82, -76]}

  - follow: to-garden
  - wait: 0.7
  - expect: {node: garden, yaw: [175, -175], in_transition: false}
  - look: {yaw: 0, pitch: 0, duration: 0.5}
  - snapshot: garden.png
  - follow: to-hall
  - wait: 0.7
  - expect: {node: hall, yaw: [-2, 2]}

  # Into the living room, recorded: the zoom-blend, then a pan across the room.
  - follow: to-living
  - expect: {node: living, in_transition: true}
  - record: {duration: 0.7, to: frames/to-living-%03d.png}
  - expect: {node: living, yaw: [20, 28], in_transition: false}
  - look: {yaw: -90, duration: 0.8, async: true}
  - record: {duration: 0.8, to: frames/living-pan-%03d.png}
  - expect: {yaw: [-90.5, -89.5], visible: [to-kitchen]}
  - snapshot: living.png

  - follow: to-kitchen
  - wait: 0.7
  - expect: {node: kitchen, yaw: [-98, -92], in_transition: false}
  - snapshot: kitchen.png
  # The bare bulb: the HDR light (200000, beyond half floats) straight above the table.
  - look: {yaw: 21.8, pitch: 56, duration: 0.5}
  - expect: {visible: [bulb]}
  - snapshot: kitchen-bulb.png

  - goto: hall
  - wait: 0.7
  - expect: {node: hall, yaw: [-0.5, 0.5], pitch: [-0.5, 0.5], fov: [89.5, 90.5], in_transition: false}
