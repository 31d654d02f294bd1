title: one room and a garden
sky: {zenith: [0.35, 0.6, 1.5], horizon: [1.6, 1.8, 2.1], ground: [0.3, 0.27, 0.22], sun: {yaw: 170, pitch: 12, diameter: 0.53, radiance: [100000, 96000, 88000]}}
shading: {ambient: 0.4, directional: 0.6, yaw: 150, pitch: 50}
materials:
  wall: {texture: brick, color: [0.55, 0.22, 0.15], color2: [0.75, 0.72, 0.66], size: [0.24, 0.075], line: 0.01, variation: 0.35}
  floor: {texture: checker, color: [0.85, 0.85, 0.82], color2: [0.06, 0.06, 0.07], size: 0.3}
  grass: {texture: grid, color: [0.2, 0.42, 0.12], color2: [0.16, 0.36, 0.1], size: 0.5, line: 0.01}
  bulb: {emission: 200000}
rooms:
  - id: room
    title: Room
    min: [0, 0, -4]
    max: [4, 2.7, 0]
    walls: wall
    floor: floor
    exterior: wall
    openings:
      - {wall: south, type: door, center: 2, width: 0.9, height: 2.1}
      - {wall: north, type: window, center: 1, width: 1.2, sill: 0.9, height: 1.2}
objects:
  - {box: {min: [1, 0, -3], max: [2, 0.8, -2]}, material: floor}
  - {sphere: {center: [2, 2.5, -2], radius: 0.05}, material: bulb}
  - {plane: {point: [0, 0, 0], normal: [0, 1, 0]}, material: grass}
viewpoints:
  - {name: centre, title: "Centre", position: [2, 1.6, -2]}
  - {name: garden, position: [2, 1.6, 3]}
