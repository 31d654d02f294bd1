# The outdoor demo tour: three real CC0 panoramas (Greg Zaal / HDRI Haven, from the world HDRIs
# of Debian's blender-data package; see source/LICENSE.txt). tools/setup.sh fetches them into
# source/, the build converts them to OCC maps in maps/ (`cmake --build build --target
# demo_maps`, which runs `occ convert source/NAME.exr maps/NAME.exr --layout cross`).
#
# The three places are unrelated, so the nodes have no positions: every hotspot is aimed by hand
# at a way out of the picture (yaw and pitch read off the equirectangular source, yaw 0 at its
# centre), and each link says where the arrival looks.
occ_tour: 1
title: "Outdoors: a courtyard, a city car park and a forest path"
start: courtyard

defaults:
  view: {yaw: 0, pitch: 0, fov: 90}
  limits: {pitch: [-85, 85], fov: [30, 110]}
  transition: {type: blend, duration: 0.5}

nodes:
  - id: courtyard
    title: Courtyard
    map: maps/courtyard.exr
    view: {yaw: -10}
    hotspots:
      - {id: to-city, title: "Out of the gate: the city", target: city, yaw: -15, pitch: -10,
         target_view: {yaw: 0, pitch: 0}}
      - {id: to-forest, title: "Round the side: the forest", target: forest, yaw: 147, pitch: -8,
         target_view: {yaw: -15, pitch: -5}, transition: {type: zoom-blend, duration: 0.8}}
      - {id: dog, title: Dog, text: "The courtyard's dog, asleep in the shade.", yaw: -150, pitch: -35}
      - {id: garage, title: Garage, text: "Double garage across the sunlit yard.", yaw: 9, pitch: 0}

  - id: city
    title: "City car park"
    map: maps/city.exr
    hotspots:
      - {id: to-courtyard, title: "Back to the courtyard", target: courtyard, yaw: 0, pitch: -15,
         target_view: {yaw: -10, pitch: 0}}
      - {id: to-forest, title: "The forest", target: forest, yaw: -92, pitch: -15,
         target_view: {yaw: -15, pitch: -5}}
      - {id: crane, title: Crane, text: "A tower crane over the building going up.", yaw: 17, pitch: 44}

  - id: forest
    title: "Forest path"
    map: maps/forest.exr
    view: {yaw: -15, pitch: -5}
    hotspots:
      - {id: to-courtyard, title: "Down the path: the courtyard", target: courtyard, yaw: -15,
         pitch: -15, target_view: {yaw: -10, pitch: 0}}
      - {id: to-city, title: "Up the steps: the city", target: city, yaw: 117, pitch: 2,
         target_view: {yaw: 0, pitch: 0}}
      - {id: sun, title: Sun, text: "The sun through the trees: the map's brightest texels.", yaw: 36, pitch: 20}
