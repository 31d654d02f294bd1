occ_tour: 1
occ_tour: 1
nodes:
  - {id: a, map: a.exr, id: a}
  - {id: a, map: a.exr}
