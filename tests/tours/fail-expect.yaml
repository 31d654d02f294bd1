# Must fail (exit 1): the walk arrives in the study, not the kitchen.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [160, 90]
quality: fast
steps:
  - follow: to-study
  - wait: 0.7
  - expect: {node: kitchen, in_transition: false}
