occ_script: 1
occ_script: 1
tour: a.yaml
tour: b.yaml
steps:
  - {look: {yaw: 1, yaw: 2}}
