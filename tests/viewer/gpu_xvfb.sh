#!/bin/sh
# The window's GPU code under Xvfb (Mesa llvmpipe), run by CTest from the source tree
# (tests/cli/viewer.cmake):
#   gpu_xvfb.sh gl TEST_BINARY            the GL checks (tests/viewer/gpu_gl_check.cpp)
#   gpu_xvfb.sh screenshots OCC COMPARE OUT  occ view --renderer cpu and --renderer gpu, --no-hud
#                                         screenshots of the same views, PSNR >= 40 dB; the
#                                         fall back beyond --gpu-memory; --bench's last line
# Exit 77 (CTest SKIP_RETURN_CODE) when xvfb-run is not installed.
set -u
mode=$1
command -v xvfb-run >/dev/null 2>&1 || { echo "xvfb-run not installed: skipped"; exit 77; }
# One X server for a whole mode (its start costs seconds): the script runs itself under
# xvfb-run once, and every window of the mode opens on that display.
if [ -z "${OCC_GPU_XVFB:-}" ]; then
  OCC_GPU_XVFB=1 ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    exec xvfb-run -a -s "-screen 0 1280x800x24" sh "$0" "$@"
fi
xvfb() {
  "$@"
}
case $mode in
  gl)
    [ -x "$2" ] || { echo "gpu-test: $2 is missing"; exit 1; }
    xvfb "$2"
    ;;
  screenshots)
    occ=$2 compare=$3 out=$4
    [ -x "$occ" ] || { echo "gpu-test: $occ is missing (build the occ target)"; exit 1; }
    rm -rf "$out" && mkdir -p "$out" || exit 1
    # Every layout (the house's hall converted), two quality presets (fast: bilinear + pixel
    # duplication + fast math; accurate: bicubic + 4x supersampling), on each renderer.
    for layout in cross clover octahedral cross-ea latlong cube; do
      map="$out/hall-$layout.exr"
      "$occ" convert tours/house/maps/hall.exr "$map" --layout $layout --width 1024 >/dev/null ||
        { echo "gpu-test: occ convert --layout $layout failed"; exit 1; }
      for q in fast accurate; do
        for r in cpu gpu; do
          shot="$out/$r-$q-$layout"
          xvfb "$occ" view "$map" --size 320x200 --frames 3 --no-hud --quality $q --renderer $r \
            --screenshot "$shot.png" 2>"$shot.log" ||
            { cat "$shot.log"; echo "gpu-test: occ view --renderer $r failed"; exit 1; }
          # The GPU path must not have fallen back.
          if grep -q "GPU renderer off" "$shot.log"; then
            cat "$shot.log"; echo "gpu-test: the GPU path fell back"; exit 1
          fi
        done
        printf '%s %s: ' $layout $q
        "$compare" "$out/gpu-$q-$layout.png" "$out/cpu-$q-$layout.png" --min-psnr 40 || exit 1
      done
    done
    # A map beyond --gpu-memory (the hall's level 0 is 43 MB of RGBA32F): one line saying why,
    # then the CPU's frame, the same picture as --renderer cpu.
    xvfb "$occ" view tours/house/tour.yaml --size 320x200 --frames 3 --no-hud --renderer gpu \
      --gpu-memory 16 --screenshot "$out/fallback.png" 2>"$out/fallback.log" ||
      { cat "$out/fallback.log"; echo "gpu-test: occ view --gpu-memory 16 failed"; exit 1; }
    cat "$out/fallback.log"
    [ "$(grep -c . "$out/fallback.log")" -eq 1 ] &&
      grep -q '^occ view: GPU renderer off (.*budget of 16 MiB): using the CPU ray caster$' \
        "$out/fallback.log" || { echo "gpu-test: not one line saying why"; exit 1; }
    xvfb "$occ" view tours/house/tour.yaml --size 320x200 --frames 3 --no-hud --renderer cpu \
      --screenshot "$out/cpu-house.png" 2>/dev/null || exit 1
    "$compare" "$out/fallback.png" "$out/cpu-house.png" --min-psnr 99 || exit 1
    # --bench: the last line is one JSON object naming the renderer.
    last=$(xvfb "$occ" view tours/house/tour.yaml --size 320x200 --renderer gpu --bench 2>&1 |
      tail -n 1)
    echo "$last"
    printf '%s' "$last" | grep -q '^{"renderer": "gpu", .*"moving_present_ms_median": [0-9]*\.[0-9][0-9], .*}$' ||
      { echo "gpu-test: --bench's last line is not the GPU renderer's JSON object"; exit 1; }
    ;;
  *) echo "gpu_xvfb.sh: unknown mode $mode"; exit 2 ;;
esac
