# Must fail (exit 2): not valid YAML (an unclosed flow mapping).
occ_script: 1
tour: ../../tours/house/tour.yaml
steps:
  - look: {yaw: 10, pitch: 5
  - wait: 1
