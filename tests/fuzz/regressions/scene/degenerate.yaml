materials:
  m: {texture: checker, size: 0, line: -1}
rooms:
  - {id: r, min: [0, 0, 0], max: [0, 0, 0], walls: m}
objects:
  - {sphere: {center: [0, 0, 0], radius: 0}, material: m}
  - {plane: {point: [0, 0, 0], normal: [0, 0, 0]}}
viewpoints:
  - {name: v, position: [0, 0, 0]}
