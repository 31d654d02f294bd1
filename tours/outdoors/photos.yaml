# The outdoor tour written from its photographs: each node names its panorama (an
# equirectangular EXR in source/, which tools/setup.sh fetches) instead of a map, and
# `occ build photos.yaml` converts them into .occ-cache/photos/ (docs/tour-format.md, "A tour
# from a folder of panoramas").
#
#   build/occ build tours/outdoors/photos.yaml
#   build/occ lint tours/outdoors/photos.yaml
#   build/occ play tours/outdoors/photos-walk.yaml --out out/photos
occ_tour: 1
title: "Outdoors, from the photographs"
start: courtyard

defaults:
  convert: {layout: cross}          # occ convert's options, for every node
  view: {fov: 90}
  limits: {pitch: [-85, 85], fov: [30, 110]}
  transition: {type: blend, duration: 0.5}

nodes:
  - id: courtyard
    title: Courtyard
    panorama: source/courtyard.exr
    view: {yaw: -10}
    hotspots:
      - {id: to-city, title: "Out of the gate: the city", target: city, yaw: -15, pitch: -10,
         target_view: {yaw: 0, pitch: 0}}
      - {id: to-forest, title: "Round the side: the forest", target: forest, yaw: 147, pitch: -8,
         target_view: {yaw: -15, pitch: -5}}
      - {id: garage, title: Garage, text: "Double garage across the sunlit yard.", yaw: 9, pitch: 0}

  - id: city
    title: "City car park"
    panorama: source/city.exr
    hotspots:
      - {id: to-courtyard, title: "Back to the courtyard", target: courtyard, yaw: 0, pitch: -15,
         target_view: {yaw: -10, pitch: 0}}

  - id: forest
    title: "Forest path"
    panorama: source/forest.exr
    convert: {layout: octahedral}   # a node's own options win, key by key
    view: {yaw: -15, pitch: -5}
    hotspots:
      - {id: to-courtyard, title: "Down the path: the courtyard", target: courtyard, yaw: -15,
         pitch: -15, target_view: {yaw: -10, pitch: 0}}
