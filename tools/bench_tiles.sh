#!/usr/bin/env bash
# Tile size of the map files: `occ convert --tile N` of one panorama for N = 32, 64, 128, 256 (or
# the sizes given): the time writeMap takes (levels and tiles; `--timing`), the file's size and
# the time to read and decode one tile of level 0 (median of 2000 at random, one thread, warm
# page cache: tests/maps/tiled_map_test.cpp, TiledMapBench). Medians of RUNS conversions.
#   tools/bench_tiles.sh [--occ BUILD/occ] [--runs N] [--width W] [PANORAMA] [-- N...]
# PANORAMA defaults to tours/outdoors/source/courtyard.exr, resized to W x W/2 (default 8192)
# with oiiotool at run time into a scratch folder (never committed).
set -euo pipefail
cd "$(dirname "$0")/.."
occ=build/occ runs=3 width=8192 pano=tours/outdoors/source/courtyard.exr
while [ $# -gt 0 ]; do
  case $1 in
    --occ) occ=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --width) width=$2; shift 2 ;;
    --help|-h) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    *) pano=$1; shift ;;
  esac
done
sizes=("$@")
[ ${#sizes[@]} -eq 0 ] && sizes=(32 64 128 256)
bench=$(dirname "$occ")/tests/occ_test_maps
[ -x "$occ" ] && [ -x "$bench" ] || { echo "bench_tiles.sh: build $occ and $bench first" >&2; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
oiiotool "$pano" --resize "${width}x$((width / 2))" -o "$dir/pano.exr"
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
printf "%-6s %12s %12s %14s %14s\n" tile "write s" "file MiB" "tile read us" "tile p90 us"
for t in "${sizes[@]}"; do
  : >"$dir/write.txt"
  for _ in $(seq "$runs"); do
    "$occ" convert "$dir/pano.exr" "$dir/m.exr" --tile "$t" --memory 16384 --timing |
      sed -nE 's/.*wrote the map \(levels and tiles\) in ([0-9.]+) s.*/\1/p' >>"$dir/write.txt"
  done
  bytes=$(stat -c %s "$dir/m.exr")
  read_line=$(OCC_TILE_BENCH_MAP="$dir/m.exr" "$bench" --gtest_also_run_disabled_tests \
    --gtest_filter='TiledMapBench.DISABLED_SingleTileReadTime' | grep '^tile ')
  med=$(sed -nE 's/.*median ([0-9.]+) us.*/\1/p' <<<"$read_line")
  p90=$(sed -nE 's/.*p90 ([0-9.]+) us.*/\1/p' <<<"$read_line")
  printf "%-6s %12s %12.1f %14s %14s\n" "$t" "$(median <"$dir/write.txt")" "$(echo "$bytes / 1048576" | bc -l)" "$med" "$p90"
done
