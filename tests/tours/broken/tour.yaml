# A tour whose second map is missing: playing a script on it must fail with exit status 1,
# naming this file, the line of the map and the node.
occ_tour: 1
nodes:
  - id: hall
    map: ../../../tours/house/maps/hall.exr
  - id: attic
    map: maps/attic.exr
