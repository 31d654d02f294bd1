#!/bin/sh
# The window's GPU code under Xvfb (Mesa llvmpipe), run by CTest from the source tree
# (tests/cli/viewer.cmake):
#   gpu_xvfb.sh gl TEST_BINARY            the GL checks (tests/viewer/gpu_gl_check.cpp)
#   gpu_xvfb.sh screenshots OCC COMPARE OUT  occ view --renderer cpu and --renderer gpu, --no-hud
#                                         screenshots of the same views, PSNR >= 40 dB; a
#                                         map streamed through a small atlas; the fall back
#                                         of each fault (OCC_GPU_FAULT); --bench's last line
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
    xvfb "$occ" view tours/house/tour.yaml --size 320x200 --frames 3 --no-hud --renderer cpu \
      --screenshot "$out/cpu-house.png" 2>/dev/null || exit 1
    # A map beyond --gpu-memory (the hall's streamed levels are 57 MB of RGBA32F, the atlas 16
    # MiB): the GPU path streams it through its atlas, the CPU's picture.
    xvfb "$occ" view tours/house/tour.yaml --size 320x200 --frames 3 --no-hud --renderer gpu \
      --gpu-memory 16 --screenshot "$out/gpu-house-16.png" 2>"$out/gpu-house-16.log" ||
      { cat "$out/gpu-house-16.log"; echo "gpu-test: occ view --gpu-memory 16 failed"; exit 1; }
    if grep -q "GPU renderer off" "$out/gpu-house-16.log"; then
      cat "$out/gpu-house-16.log"; echo "gpu-test: the GPU path fell back at 16 MiB"; exit 1
    fi
    printf 'house --gpu-memory 16: '
    "$compare" "$out/gpu-house-16.png" "$out/cpu-house.png" --min-psnr 40 || exit 1
    # Faults (the coarsest levels beyond the atlas are gpu_gl_check.cpp's): a shader that does
    # not compile, an atlas that cannot be allocated (OCC_GPU_FAULT, docs/viewer.md): one line
    # saying why, then the CPU's frame (the same picture as --renderer cpu, so not black).
    oiiotool --create 320x200 3 -d uint8 -o "$out/black.png" ||
      { echo "gpu-test: oiiotool --create failed"; exit 1; }
    for fault in shader texture; do
      case $fault in
        shader) why='OCC shader does not compile: .*' ;;
        texture) why='the tile atlas (.*) cannot be allocated (GL error [0-9]*)' ;;
      esac
      OCC_GPU_FAULT=$fault xvfb "$occ" view tours/house/tour.yaml --size 320x200 --frames 3 \
        --no-hud --renderer gpu --screenshot "$out/fault-$fault.png" \
        2>"$out/fault-$fault.log" ||
        { cat "$out/fault-$fault.log"; echo "gpu-test: occ view ($fault) failed"; exit 1; }
      cat "$out/fault-$fault.log"
      [ "$(grep -c . "$out/fault-$fault.log")" -eq 1 ] &&
        grep -q "^occ view: GPU renderer off ($why): using the CPU ray caster\$" \
          "$out/fault-$fault.log" || { echo "gpu-test: $fault: not one line saying why"; exit 1; }
      "$compare" "$out/fault-$fault.png" "$out/cpu-house.png" --min-psnr 99 || exit 1
      "$compare" "$out/fault-$fault.png" "$out/black.png" --min-fraction 0.9 || exit 1
    done
    # --bench: the last line is one JSON object naming the renderer.
    last=$(xvfb "$occ" view tours/house/tour.yaml --size 320x200 --renderer gpu --bench 2>&1 |
      tail -n 1)
    echo "$last"
    printf '%s' "$last" | grep -q '^{"renderer": "gpu", .*"moving_present_ms_median": [0-9]*\.[0-9][0-9], .*}$' ||
      { echo "gpu-test: --bench's last line is not the GPU renderer's JSON object"; exit 1; }
    ;;
  *) echo "gpu_xvfb.sh: unknown mode $mode"; exit 2 ;;
esac
