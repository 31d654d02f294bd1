# Must fail (exit 1): the hall turned round is not the hall's golden; the RMSE is printed and a
# difference image written beside the output.
occ_script: 1
tour: ../../tours/house/tour.yaml
size: [160, 90]
quality: balanced
steps:
  - look: {yaw: 180}
  - expect_image: {golden: golden/hall.exr, max_rmse: 0.01}
