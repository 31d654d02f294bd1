occ_tour: 1
nodes:
  - id: a
    map: a.exr
    view: {yaw: .nan, pitch: .inf, fov: 1e400}
    north: -.inf
    position: [1e400, .NaN, 0]
    limits: {yaw: [.nan, .inf], pitch: [-1e400, 1e400]}
    transition: {type: blend, duration: .inf}
