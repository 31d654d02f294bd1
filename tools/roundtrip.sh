#!/usr/bin/env bash
# Round trip of equirectangular panoramas through every layout: convert to LAYOUT at the default
# delta, `occ info` of the map, convert back to a latlong of the source's width, and the PSNR of
# that against the source (oiiotool --diff, peak = the source's largest value, so HDR suns weigh
# in). Prints one table row per panorama and layout.
#   tools/roundtrip.sh [--occ BUILD/occ] PANORAMA.exr... [-- LAYOUT...]
set -euo pipefail
occ=build/occ
if [ "${1:-}" = "--occ" ]; then occ=$2; shift 2; fi
if [ "${1:-}" = "--help" ] || [ $# -eq 0 ]; then
  sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
panos=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do panos+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
layouts=("$@")
[ ${#layouts[@]} -eq 0 ] && layouts=(cross clover octahedral cross-ea latlong cube)
[ -x "$occ" ] || { echo "roundtrip.sh: $occ is not built (tools/setup.sh build)" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
printf "%-14s %-11s %12s %8s %10s %12s %9s\n" panorama layout texels type mean_lum "back PSNR" "seconds"
for p in "${panos[@]}"; do
  [ -r "$p" ] || { echo "roundtrip.sh: $p: cannot be read" >&2; exit 1; }
  name=$(basename "$p" .exr)
  width=$(oiiotool --info "$p" | sed -E 's/.*: *([0-9]+) x.*/\1/')
  for l in "${layouts[@]}"; do
    start=$(date +%s%N)
    "$occ" convert "$p" "$dir/m.exr" --layout "$l" > /dev/null
    "$occ" convert "$dir/m.exr" "$dir/back.exr" --layout latlong --width "$width" > /dev/null
    ms=$(( ($(date +%s%N) - start) / 1000000 ))
    read -r texels ptype lum < <("$occ" info "$dir/m.exr" --json | python3 -c \
      'import json,sys; d=json.load(sys.stdin); print(d["texels"], d["pixel_type"], "%.5g" % d["luminance"]["mean"])')
    # The map file keeps a guard band of 4 texels (latlong too) and its coarser levels as further
    # parts: level 0 without the band is the panorama.
    diff=$(oiiotool "$p" "$dir/back.exr" --subimage 0 --cut "${width}x$((width / 2))+4+4" --diff 2>&1 || true)
    psnr=$(sed -nE 's/.*Peak SNR = *([0-9.inf]+).*/\1/p' <<< "$diff")
    # oiiotool prints no figures for identical images (latlong to latlong is a copy).
    if [ -z "$psnr" ] && grep -q '^PASS' <<< "$diff"; then psnr=identical; fi
    [ "$psnr" = identical ] || psnr="${psnr:-?} dB"
    printf "%-14s %-11s %12s %8s %10s %12s %9s\n" "$name" "$l" "$texels" "$ptype" "$lum" "$psnr" "$((ms / 1000)).$(printf %03d $((ms % 1000)))"
  done
done
