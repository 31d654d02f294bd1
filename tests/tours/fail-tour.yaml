# Must fail (exit 1): the tour does not exist.
occ_script: 1
tour: no-such-tour.yaml
steps:
  - wait: 1
