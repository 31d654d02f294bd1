# Must fail (exit 1): the golden does not exist.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [160, 90]
quality: fast
steps:
  - expect_image: {golden: golden/no-such-golden.exr, max_rmse: 0.01}
