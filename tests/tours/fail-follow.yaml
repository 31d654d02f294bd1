# Must fail (exit 1): the hall has no hotspot 'to-kitchen' (the living room has), and playback
# stops there.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [160, 90]
quality: fast
steps:
  - follow: to-kitchen
  - expect: {node: kitchen}
