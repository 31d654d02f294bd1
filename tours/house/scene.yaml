# A house of five rooms and a garden: the synthetic ground truth of the demo tour
# (docs/scene-format.md). Metres; +Y up, north is -Z (forward), east is +X.
#
# Plan (looking down, north up), every room 2.7 m high, floors at y = 0:
#
#   z = -9  +-----------+---------------------------+
#           |  kitchen  |          living           |
#           |           D                           |
#   z = -4  +-----------+------DD-------+-----------+
#           |   study   D     hall      D  bedroom  |
#           |           |               |           |
#   z =  0  +-----------+------DD-------+-----------+
#          x=0         x=4             x=8         x=12
#                         garden (south)
#
# Doorways (D): hall-study, hall-bedroom, hall-living, living-kitchen, and the front door from
# the hall to the garden, in line with the hall-living doorway so that the garden sees through
# the hall into the living room and out of its north windows. The low winter sun (yaw 170,
# pitch 12, radiance 1e5) shines in through the front door and the bedroom's south window; the
# kitchen's bare bulb is 2e5. Both are far above half's 65504.
title: "House: hall, study, bedroom, kitchen, living room and garden"

sky:
  zenith: [0.35, 0.6, 1.5]
  horizon: [1.6, 1.8, 2.1]
  ground: [0.3, 0.27, 0.22]
  sun: {yaw: 170, pitch: 12, diameter: 0.53, radiance: [100000, 96000, 88000]}

shading: {ambient: 0.4, directional: 0.6, yaw: 150, pitch: 50}

materials:
  # Walls
  brick_red:  {texture: brick, color: [0.55, 0.22, 0.15], color2: [0.75, 0.72, 0.66], size: [0.24, 0.075], line: 0.01, variation: 0.35}
  brick_ext:  {texture: brick, color: [0.62, 0.35, 0.25], color2: [0.8, 0.78, 0.72], size: [0.24, 0.075], line: 0.012, variation: 0.3}
  tiles_wall: {texture: grid, color: [0.85, 0.88, 0.9], color2: [0.35, 0.35, 0.38], size: 0.15, line: 0.003, variation: 0.08}
  wallpaper:  {texture: grid, color: [0.72, 0.66, 0.5], color2: [0.3, 0.42, 0.3], size: [0.2, 0.05], line: 0.004}
  panelling:  {texture: brick, color: [0.45, 0.28, 0.14], color2: [0.12, 0.07, 0.04], size: [1.2, 0.15], line: 0.004, variation: 0.3}
  pastel:     {texture: checker, color: [0.75, 0.62, 0.7], color2: [0.62, 0.7, 0.8], size: 0.1}
  # Floors and ceilings
  tiles_bw:   {texture: checker, color: [0.85, 0.85, 0.82], color2: [0.06, 0.06, 0.07], size: 0.3}
  terracotta: {texture: checker, color: [0.6, 0.3, 0.18], color2: [0.5, 0.24, 0.14], size: 0.2, variation: 0.2}
  oak_floor:  {texture: brick, color: [0.62, 0.44, 0.26], color2: [0.25, 0.16, 0.08], size: [1.0, 0.12], line: 0.003, variation: 0.3}
  dark_floor: {texture: brick, color: [0.35, 0.22, 0.12], color2: [0.1, 0.06, 0.03], size: [0.9, 0.1], line: 0.003, variation: 0.25}
  carpet:     {texture: grid, color: [0.3, 0.35, 0.55], color2: [0.2, 0.22, 0.35], size: 0.05, line: 0.002, variation: 0.15}
  ceiling:    {texture: grid, color: [0.88, 0.88, 0.86], color2: [0.6, 0.6, 0.6], size: 0.6, line: 0.01}
  # Furniture
  wood:       {texture: brick, color: [0.5, 0.32, 0.17], color2: [0.42, 0.26, 0.13], size: [0.6, 0.04], line: 0.002, variation: 0.2}
  white:      {color: [0.8, 0.8, 0.78]}
  steel:      {color: [0.55, 0.57, 0.6]}
  fabric:     {texture: checker, color: [0.55, 0.12, 0.1], color2: [0.4, 0.08, 0.07], size: 0.04}
  linen:      {texture: grid, color: [0.9, 0.88, 0.82], color2: [0.6, 0.6, 0.7], size: 0.08, line: 0.004}
  books:      {texture: brick, color: [0.3, 0.4, 0.6], color2: [0.1, 0.08, 0.06], size: [0.04, 0.3], line: 0.004, variation: 0.6}
  rug:        {texture: checker, color: [0.7, 0.55, 0.2], color2: [0.25, 0.1, 0.3], size: 0.12}
  chrome:     {texture: checker, color: [0.9, 0.9, 0.9], color2: [0.2, 0.2, 0.2], size: 0.03}
  # Garden
  grass:      {texture: checker, color: [0.2, 0.42, 0.12], color2: [0.16, 0.36, 0.1], size: 0.5, variation: 0.3}
  path:       {texture: grid, color: [0.6, 0.58, 0.55], color2: [0.3, 0.3, 0.3], size: 0.4, line: 0.01, variation: 0.2}
  hedge:      {texture: checker, color: [0.1, 0.3, 0.08], color2: [0.14, 0.35, 0.1], size: 0.07, variation: 0.4}
  bark:       {texture: brick, color: [0.3, 0.2, 0.12], color2: [0.15, 0.1, 0.06], size: [0.05, 0.3], line: 0.01}
  foliage:    {texture: checker, color: [0.15, 0.4, 0.1], color2: [0.25, 0.5, 0.12], size: 0.15, variation: 0.3}
  # Lights (emission in linear radiance; the bulb is far above half's 65504)
  bulb:       {emission: 200000}
  lamp_warm:  {emission: [40, 32, 22]}
  lamp_cool:  {emission: [25, 28, 32]}
  screen:     {emission: [3, 4, 6], texture: grid, color: 0, color2: 0, size: 0.02, line: 0.002}

rooms:
  - id: hall
    title: Hall
    min: [4, 0, -4]
    max: [8, 2.7, 0]
    walls: brick_red
    floor: tiles_bw
    ceiling: ceiling
    exterior: brick_ext
    openings:
      - {wall: south, type: door, center: 6, width: 1.2}       # front door to the garden
      - {wall: south, type: window, center: 7.3, width: 0.7}
      - {wall: north, type: door, center: 6, width: 1.6, height: 2.3}  # to the living room
      - {wall: west, type: door, center: -2, width: 1.0}       # to the study
      - {wall: east, type: door, center: -1.5, width: 1.0}     # to the bedroom
  - id: study
    title: Study
    min: [0, 0, -4]
    max: [4, 2.7, 0]
    walls: panelling
    floor: dark_floor
    ceiling: ceiling
    exterior: brick_ext
    openings:
      - {wall: west, type: window, center: -2, width: 1.6}
      - {wall: south, type: window, center: 2, width: 1.4}
  - id: bedroom
    title: Bedroom
    min: [8, 0, -4]
    max: [12, 2.7, 0]
    walls: pastel
    floor: carpet
    ceiling: ceiling
    exterior: brick_ext
    openings:
      - {wall: south, type: window, center: 10, width: 1.2}
      - {wall: east, type: window, center: -2.5, width: 1.4}
  - id: kitchen
    title: Kitchen
    min: [0, 0, -9]
    max: [4, 2.7, -4]
    walls: tiles_wall
    floor: terracotta
    ceiling: ceiling
    exterior: brick_ext
    openings:
      - {wall: north, type: window, center: 2, width: 1.6}
      - {wall: west, type: window, center: -6.5, width: 1.2, sill: 1.1, height: 1.0}
  - id: living
    title: Living room
    min: [4, 0, -9]
    max: [12, 2.7, -4]
    walls: wallpaper
    floor: oak_floor
    ceiling: ceiling
    exterior: brick_ext
    openings:
      - {wall: west, type: door, center: -6.5, width: 1.2}     # to the kitchen
      - {wall: north, type: window, center: 6.5, width: 1.8, sill: 0.5, height: 1.8}
      - {wall: north, type: window, center: 9.5, width: 1.8, sill: 0.5, height: 1.8}
      - {wall: east, type: window, center: -6.5, width: 2.0}

objects:
  - {type: plane, point: [0, 0, 0], normal: [0, 1, 0], material: grass}
  # Hall: console table, a vase, a coat stand, a ceiling lamp
  - {type: box, min: [7.55, 0, -3.6], max: [7.95, 0.85, -2.4], material: wood}
  - {type: sphere, center: [7.75, 1.0, -3.0], radius: 0.15, material: chrome}
  - {type: box, min: [4.2, 0, -0.8], max: [4.26, 1.8, -0.74], material: steel}
  - {type: sphere, center: [4.23, 1.85, -0.77], radius: 0.08, material: fabric}
  - {type: sphere, center: [6, 2.45, -2], radius: 0.15, material: lamp_warm}
  # Study: desk, screen, bookshelf, chair, desk lamp
  - {type: box, min: [0.3, 0.72, -3.6], max: [1.1, 0.76, -2.2], material: wood}
  - {type: box, min: [0.3, 0, -3.6], max: [1.1, 0.72, -3.3], material: wood}
  - {type: box, min: [0.35, 0.76, -3.2], max: [0.4, 1.2, -2.6], material: screen}
  - {type: box, min: [1.5, 0, -3.95], max: [3.5, 2.2, -3.6], material: books}
  - {type: box, min: [1.3, 0.45, -3.1], max: [1.75, 0.5, -2.65], material: fabric}
  - {type: sphere, center: [0.6, 1.05, -2.35], radius: 0.06, material: lamp_cool}
  - {type: sphere, center: [2, 2.45, -2], radius: 0.15, material: lamp_warm}
  # Bedroom: bed with pillow, wardrobe, nightstand with lamp
  - {type: box, min: [9.4, 0, -3.9], max: [11.0, 0.5, -1.9], material: linen}
  - {type: box, min: [9.5, 0.5, -3.85], max: [10.9, 0.65, -3.45], material: white}
  - {type: box, min: [8.05, 0, -3.95], max: [8.65, 2.1, -2.6], material: wood}
  - {type: box, min: [11.1, 0, -3.9], max: [11.5, 0.55, -3.5], material: wood}
  - {type: sphere, center: [11.3, 0.7, -3.7], radius: 0.1, material: lamp_warm}
  - {type: sphere, center: [10, 2.45, -2], radius: 0.15, material: lamp_cool}
  # Kitchen: counters, stove, table with a checked cloth, the bare bulb
  - {type: box, min: [0.0, 0, -8.95], max: [0.6, 0.9, -4.6], material: white}
  - {type: box, min: [0.6, 0, -8.95], max: [3.4, 0.9, -8.35], material: white}
  - {type: box, min: [1.2, 0.9, -8.9], max: [1.8, 0.92, -8.4], material: chrome}
  - {type: box, min: [2.2, 0.72, -6.2], max: [3.4, 0.76, -5.2], material: rug}
  - {type: box, min: [2.25, 0, -6.15], max: [2.3, 0.72, -6.1], material: steel}
  - {type: box, min: [3.3, 0, -6.15], max: [3.35, 0.72, -6.1], material: steel}
  - {type: box, min: [2.25, 0, -5.3], max: [2.3, 0.72, -5.25], material: steel}
  - {type: box, min: [3.3, 0, -5.3], max: [3.35, 0.72, -5.25], material: steel}
  - {type: sphere, center: [2, 2.4, -6.5], radius: 0.04, material: bulb}
  # Living room: sofa, coffee table on a rug, shelves, two lamps
  - {type: box, min: [5.0, 0, -5.0], max: [8.0, 0.45, -4.2], material: fabric}
  - {type: box, min: [5.0, 0.45, -4.45], max: [8.0, 0.9, -4.2], material: fabric}
  - {type: box, min: [5.0, 0, -8.0], max: [8.6, 0.01, -5.6], material: rug}
  - {type: box, min: [5.8, 0.01, -7.2], max: [7.6, 0.45, -6.4], material: wood}
  - {type: sphere, center: [6.7, 0.6, -6.8], radius: 0.15, material: chrome}
  - {type: box, min: [11.6, 0, -5.5], max: [11.95, 2.0, -4.3], material: books}
  - {type: box, min: [11.6, 0, -8.9], max: [11.95, 2.0, -7.7], material: books}
  - {type: sphere, center: [6.5, 2.45, -6.5], radius: 0.18, material: lamp_warm}
  - {type: sphere, center: [9.5, 2.45, -6.5], radius: 0.18, material: lamp_warm}
  # Garden: a path to the front door, hedges, a tree
  - {type: box, min: [5.4, 0, 0], max: [6.6, 0.02, 9], material: path}
  - {type: box, min: [-2, 0, 9], max: [14, 1.2, 9.6], material: hedge}
  - {type: box, min: [-2.6, 0, -11], max: [-2, 1.2, 9.6], material: hedge}
  - {type: box, min: [14, 0, -11], max: [14.6, 1.2, 9.6], material: hedge}
  - {type: box, min: [0.3, 0, 3.8], max: [0.7, 2.2, 4.2], material: bark}
  - {type: sphere, center: [0.5, 3.2, 4], radius: 1.3, material: foliage}

# One viewpoint per room at eye height (1.6 m), named by room id, and one in the garden.
viewpoints:
  - {name: hall, title: "Hall", position: [6, 1.6, -2]}
  - {name: study, title: "Study", position: [2, 1.6, -1.5]}
  - {name: bedroom, title: "Bedroom", position: [10, 1.6, -1.2]}
  - {name: kitchen, title: "Kitchen", position: [1.8, 1.6, -6]}
  - {name: living, title: "Living room", position: [8, 1.6, -6.5]}
  - {name: garden, title: "Garden, facing the front door", position: [6, 1.6, 5]}
