# Must fail (exit 2): an invalid script, every problem reported at once.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [160, 90]
quality: balnced
steps:
  - lok: {yaw: 10}
  - look: {yaw: 10, durration: 1}
  - click: [200, 10]
  - goto: kitchn
  - record: {duration: 1, to: frames.png}
