#!/bin/sh
# End-to-end tests of occ view in a real window under Xvfb (Mesa llvmpipe), run by CTest from the
# source tree (tests/cli/viewer.cmake):
#   xvfb_test.sh script  OCC COMPARE OUT  the script-driven window's --no-hud screenshot against
#                                         occ play's snapshot of the same view
#   xvfb_test.sh hud     OCC COMPARE OUT  the HUD and markers really draw: the screenshot with the
#                                         HUD differs from the one without over a stated area
#   xvfb_test.sh edit    OCC COMPARE OUT  --edit draws its HUD, leaves an unedited tour as it was,
#                                         and is a usage error on a map
#   xvfb_test.sh nodisplay OCC            no display: one line pointing to occ play, exit status 1
# Exit 77 (CTest SKIP_RETURN_CODE) when xvfb-run is not installed.
set -u
mode=$1 occ=$2
# A missing binary is a failure, not a skip (the skip is for a missing xvfb-run only).
[ -x "$occ" ] || { echo "view-test: $occ is missing (build the occ target)"; exit 1; }
# Under the sanitizer build, Mesa and Xlib keep allocations until exit that LeakSanitizer reports
# as leaks; they are not ours (occ_test_viewer keeps leak detection for the viewer's own logic).
xvfb() {
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    xvfb-run -a -s "-screen 0 1280x800x24" "$@"
}
if [ "$mode" = nodisplay ]; then
  out=$(env -u DISPLAY -u WAYLAND_DISPLAY "$occ" view tours/house/tour.yaml 2>&1)
  rc=$?
  echo "$out"
  [ "$rc" -eq 1 ] || { echo "view-test: exit status $rc, expected 1"; exit 1; }
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || { echo "view-test: more than one line"; exit 1; }
  printf '%s' "$out" | grep -q "occ view: cannot open a window (.*); \`occ play\` renders tours without a display" ||
    { echo "view-test: unexpected message"; exit 1; }
  exit 0
fi
compare=$3 out=$4
command -v xvfb-run >/dev/null 2>&1 || { echo "xvfb-run not installed: skipped"; exit 77; }
rm -rf "$out" && mkdir -p "$out/play" "$out/view" || exit 1
case $mode in
  script)
    "$occ" play tests/viewer/view_script.yaml --out "$out/play" --quiet || { echo "view-test: occ play failed"; exit 1; }
    # 33 frames of script (0.8 s wait, 0.3 s look at 30 fps), then at rest after 0.15 s: 60 is
    # well past the rest frame.
    xvfb "$occ" view --script tests/viewer/view_script.yaml --out "$out/view" --frames 60 \
      --screenshot "$out/view/window.png" --no-hud || { echo "view-test: occ view failed"; exit 1; }
    # The same frame through the same tone map: the window must show it exactly. One level of
    # rounding anywhere (a driver's texture path) is tolerated on at most 0.1 % of the pixels.
    "$compare" "$out/view/window.png" "$out/play/view.png" --max-diff 1 --max-fraction 0.001
    ;;
  hud)
    xvfb "$occ" view tours/house/tour.yaml --size 320x180 --frames 3 --quality fast \
      --screenshot "$out/view/hud.png" || exit 1
    xvfb "$occ" view tours/house/tour.yaml --size 320x180 --frames 3 --quality fast --no-hud \
      --screenshot "$out/view/plain.png" || exit 1
    # The HUD's text box alone covers more than 10 % of a 320x180 window.
    "$compare" "$out/view/hud.png" "$out/view/plain.png" --min-fraction 0.10
    ;;
  edit)
    # --edit opens the window with the edit mode's HUD (a window more than the plain HUD), and a
    # run without edits leaves the tour file as it was; --edit on a map is a usage error.
    mkdir -p "$out/edit" && cp tours/house/tour.yaml "$out/edit/tour.yaml" &&
      cp -r tours/house/maps "$out/edit/maps" || exit 1
    xvfb "$occ" view "$out/edit/tour.yaml" --edit --size 320x180 --frames 3 --quality fast \
      --screenshot "$out/view/edit.png" || { echo "view-test: occ view --edit failed"; exit 1; }
    xvfb "$occ" view "$out/edit/tour.yaml" --size 320x180 --frames 3 --quality fast \
      --screenshot "$out/view/hud.png" || exit 1
    cmp tours/house/tour.yaml "$out/edit/tour.yaml" || { echo "view-test: the tour changed"; exit 1; }
    # The edit window covers more than 10 % of a 320x180 window.
    "$compare" "$out/view/edit.png" "$out/view/hud.png" --min-fraction 0.10 || exit 1
    "$occ" view "$out/edit/maps/hall.exr" --edit --frames 1 >/dev/null 2>&1
    rc=$?
    [ "$rc" -eq 2 ] || { echo "view-test: --edit on a map: exit status $rc, expected 2"; exit 1; }
    ;;
  *) echo "xvfb_test.sh: unknown mode $mode"; exit 2 ;;
esac
