materials:
  m: {texture: grid, size: 1e-300, line: 1e300}
rooms:
  - {id: r, min: [-1e300, -1e300, -1e300], max: [1e300, 1e300, 1e300], walls: m, openings: [{wall: north, type: door, center: 1e300, width: 1e300, height: 1e300}]}
viewpoints:
  - {name: v, position: [0, 1, 0]}
