# Must fail (exit 1): one of the tour's maps is missing.
occ_script: 1
tour: broken/tour.yaml
size: [160, 90]
steps:
  - wait: 1
