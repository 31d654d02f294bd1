occ_tour: 1
nodes: &n
  - id: a
    map: a.exr
    hotspots: [{id: h, target: a, yaw: 1e308, pitch: -1e-320}]
start: *n
