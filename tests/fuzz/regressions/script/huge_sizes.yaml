occ_script: 1
tour: tour.yaml
size: [2147483647, 2147483647]
fps: 1e9
steps:
  - record: {duration: 1e9, to: 'f-%d.png'}
  - click: [-2147483648, 99999999999]
