#!/bin/sh
# Regenerates the golden images of the playback tests (tests/tours/golden/*.exr): plays every
# script of tests/tours/ that has expect_image steps (except the must-fail ones) with
# --update-goldens, which writes each expect_image frame as its golden instead of comparing.
# Review the new goldens (e.g. `git diff --stat`, or look at them in any EXR viewer) before
# committing them.
#   tools/update_goldens.sh            # uses build/
#   BUILD=build-play tools/update_goldens.sh
set -eu
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
cmake --build "$BUILD" --target occ demo_maps
for script in tests/tours/*.yaml; do
  case "$(basename "$script")" in fail-*) continue ;; esac
  grep -q 'expect_image:' "$script" || continue
  echo "updating the goldens of $script"
  "$BUILD/occ" play "$script" --out "$BUILD/test-tmp/play/update-goldens" --quiet --update-goldens
done
