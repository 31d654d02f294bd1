# A walk over the tour built from the photographs (photos.yaml): courtyard -> city -> courtyard
# -> forest -> courtyard, each arrival's node and view checked.
#   build/occ build tours/outdoors/photos.yaml && build/occ play tours/outdoors/photos-walk.yaml --out out/photos
occ_script: 1
tour: photos.yaml
size: [320, 180]
fps: 30
quality: balanced
steps:
  - expect: {node: courtyard, yaw: [-10.5, -9.5], in_transition: false, visible: [to-city, garage]}
  - snapshot: courtyard.png
  - follow: to-city
  - wait: 0.6
  - expect: {node: city, yaw: [-0.5, 0.5], pitch: [-0.5, 0.5], in_transition: false}
  - snapshot: city.png
  - follow: to-courtyard
  - wait: 0.6
  - expect: {node: courtyard, yaw: [-10.5, -9.5], in_transition: false}
  - follow: to-forest
  - wait: 0.6
  - expect: {node: forest, yaw: [-15.5, -14.5], pitch: [-5.5, -4.5], in_transition: false}
  - snapshot: forest.png
  - follow: to-courtyard
  - wait: 0.6
  - expect: {node: courtyard, in_transition: false}
