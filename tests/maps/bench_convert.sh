#!/bin/sh
# Conversion speed (a benchmark, not a test): an 8192 x 4096 float equirect made from any
# panorama, converted to each layout at its own resolution; `occ convert --timing` prints the
# resampling time and Mtexels/s (output texels, guard band included).
#   tests/maps/bench_convert.sh BUILD/occ PANORAMA.exr [LAYOUT...]
set -eu
occ=${1:?usage: bench_convert.sh OCC_BINARY PANORAMA [LAYOUT...]}
pano=${2:?usage: bench_convert.sh OCC_BINARY PANORAMA [LAYOUT...]}
shift 2
layouts=${*:-cross octahedral cube}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
oiiotool "$pano" --resize 8192x4096 -d float -o "$dir/in8192.exr"
for l in $layouts; do
  echo "== $l"
  "$occ" convert "$dir/in8192.exr" "$dir/out-$l.exr" --layout "$l" --timing
done
