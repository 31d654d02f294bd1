sky:
  sun: {yaw: .nan, pitch: .inf, diameter: 1e400, radiance: [-.inf, 1, 1]}
shading: {ambient: .NaN}
rooms:
  - {id: r, min: [.nan, 0, 0], max: [1e400, 1, 1]}
