occ_tour: 1
title: Demo house
start: hall
defaults:
  view: {yaw: 0, pitch: 0, fov: 90}
  limits: {pitch: [-85, 85], fov: [30, 110], yaw: [-180, 180]}
  transition: {type: zoom-blend, duration: 0.8}
  exposure: 0
nodes:
  - id: hall
    title: Hall
    map: maps/hall.exr
    north: 0
    position: [0, 1.6, 0]
    view: {yaw: 30}
    limits: {yaw: [-90, 90]}
    hotspots:
      - id: to-kitchen
        title: Kitchen
        target: kitchen
        yaw: 75
        pitch: -5
        target_view: {yaw: 180, pitch: 0, fov: 70}
        transition: {type: cut}
      - {id: info, title: Info, text: "A lamp", yaw: -20, pitch: 10}
  - id: kitchen
    map: maps/kitchen.exr
    position: [4, 1.6, -3]
    exposure: -1.5
    transition: {type: blend, duration: 0}
    hotspots:
      - {id: back, target: hall}
