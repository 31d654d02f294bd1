occ_tour: 99999999999999999999999
nodes:
  - {id: a, map: a.exr, position: [0x7fffffffffffffff, -0, 1e-400]}
