# The house demo tour: six nodes over the synthetic house of scene.yaml (its maps, maps/*.exr,
# are rendered by the build: `cmake --build build --target demo_maps`, never committed).
#
# Node positions are the scene's viewpoints (metres, +Y up, north is -Z), so link hotspots
# without yaw/pitch point at the node they lead to and the arrival view faces the direction of
# travel. Two links (hall <-> living) are aimed by hand: the straight line between the two
# viewpoints grazes the wall beside the doorway, so the hotspot sits on the doorway's floor.
occ_tour: 1
title: "House: hall, study, bedroom, kitchen, living room and garden"
start: hall

defaults:
  view: {yaw: 0, pitch: 0, fov: 90}
  limits: {pitch: [-85, 85], fov: [30, 110]}
  transition: {type: zoom-blend, duration: 0.6}

nodes:
  - id: hall
    title: Hall
    map: maps/hall.exr
    position: [6, 1.6, -2]
    hotspots:
      - {id: to-living, title: "Living room", target: living, yaw: 0, pitch: -20}
      - {id: to-study, title: Study, target: study}
      - {id: to-bedroom, title: Bedroom, target: bedroom}
      - {id: to-garden, title: "Front door: garden", target: garden}
      - id: vase
        title: Vase
        text: "A chrome vase on the console table: it mirrors the front door."
        yaw: 60.3
        pitch: -16.6

  - id: study
    title: Study
    map: maps/study.exr
    position: [2, 1.6, -1.5]
    view: {yaw: -60}
    hotspots:
      - {id: to-hall, title: Hall, target: hall}
      - id: screen
        title: Screen
        text: "The desk's screen glows at 3-6 in linear radiance: above 1, so it blooms in PNGs."
        yaw: -49.3
        pitch: -16.1

  - id: bedroom
    title: Bedroom
    map: maps/bedroom.exr
    position: [10, 1.6, -1.2]
    hotspots:
      - {id: to-hall, title: Hall, target: hall}

  - id: kitchen
    title: Kitchen
    map: maps/kitchen.exr
    position: [1.8, 1.6, -6]
    hotspots:
      - {id: to-living, title: "Living room", target: living}
      - id: bulb
        title: "Bare bulb"
        text: "The HDR light: 200000 in linear radiance, three times half-float's 65504."
        yaw: 21.8
        pitch: 56

  - id: living
    title: "Living room"
    map: maps/living.exr
    position: [8, 1.6, -6.5]
    hotspots:
      - {id: to-hall, title: Hall, target: hall, yaw: -141.3, pitch: -20}
      - {id: to-kitchen, title: Kitchen, target: kitchen}

  - id: garden
    title: "Garden, facing the front door"
    map: maps/garden.exr
    position: [6, 1.6, 5]
    hotspots:
      - {id: to-hall, title: "Front door: hall", target: hall}
      - id: tree
        title: Tree
        text: "The garden's tree; the low winter sun is behind you (yaw 170)."
        yaw: -79.7
        pitch: 16
