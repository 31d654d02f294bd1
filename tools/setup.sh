#!/usr/bin/env bash
# One-command set-up of occ on Debian 12: installs the Debian packages the project needs (as root,
# or through sudo), fetches the CC0 HDR panoramas of the outdoor demo from Debian's blender-data
# package, configures and builds into build/. Idempotent: a second run installs nothing and only
# lets CMake check that the build is up to date.
#
#   tools/setup.sh            set up and build
#   tools/setup.sh demo       ... then play the demo house tour (recording + contact sheet in out/)
#   tools/setup.sh test       ... then run the test suite (CTest)
#   tools/setup.sh sanitize   ... then build build-asan/ (ASan + UBSan) and run the suite there,
#                             then the ThreadSanitizer run below
#   tools/setup.sh tsan       ... then build-tsan/ (ThreadSanitizer) and run the tests of what
#                             shares memory between threads: the tile cache, streamed frames,
#                             the node cache
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
ACTION=${1:-build}
JOBS=${OCC_JOBS:-$(nproc)}
# Paths relative to the checkout in ccache's keys, so that every clone shares one cache.
export CCACHE_BASEDIR="$ROOT" CCACHE_NOHASHDIR=1

log() { printf '[setup] %s\n' "$*" >&2; }

PACKAGES=(
  build-essential cmake pkg-config git
  libglm-dev libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev libpng-dev
  libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libtbb-dev libxsimd-dev
  libglfw3-dev libimgui-dev libgl-dev libgl1-mesa-dri xvfb xauth
  hugin-tools python3 python3-matplotlib clang libclang-rt-14-dev ccache parallel
)

as_root() {
  if [ "$(id -u)" -eq 0 ]; then "$@"; elif command -v sudo >/dev/null; then sudo "$@"; else
    log "need root (or sudo) to run: $*"; exit 1
  fi
}

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  log "installing ${#missing[@]} Debian packages: ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  log "Debian packages: all ${#PACKAGES[@]} present"
fi

# The outdoor demo's panoramas: the world HDRIs of blender-data (CC0, Greg Zaal / HDRI Haven).
SRC=tours/outdoors/source
if [ ! -f "$SRC/forest.exr" ] || [ ! -f "$SRC/city.exr" ] || [ ! -f "$SRC/courtyard.exr" ]; then
  log "fetching the CC0 panoramas from Debian's blender-data package"
  tmp=$(mktemp -d)
  (cd "$tmp" && apt-get download blender-data >/dev/null 2>&1 || as_root apt-get download blender-data >/dev/null)
  dpkg -x "$tmp"/blender-data_*.deb "$tmp/x"
  mkdir -p "$SRC"
  for n in courtyard city forest; do
    cp "$tmp/x/usr/share/blender/datafiles/studiolights/world/$n.exr" "$SRC/$n.exr"
  done
  cp "$tmp/x/usr/share/blender/datafiles/studiolights/world/license.txt" "$SRC/LICENSE.txt" 2>/dev/null || true
  rm -rf "$tmp"
fi

configure_and_build() {  # DIR [cmake args...]
  local dir=$1; shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    log "configuring $dir"
    # ccache makes rebuilds of unchanged sources (a second clone, CI) take seconds.
    cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER_LAUNCHER=ccache "$@" >/dev/null
  fi
  log "building $dir"
  if ! cmake --build "$dir" -j "$JOBS" >"$dir/build.log" 2>&1; then
    grep -E "error|Error" "$dir/build.log" | head -40 >&2
    log "build failed: see $dir/build.log"; exit 1
  fi
  local warnings
  warnings=$(grep -c "warning:" "$dir/build.log" || true)
  if [ "$warnings" -gt 0 ]; then log "$warnings compiler warnings (see $dir/build.log)"; fi
}

configure_and_build_targets() {  # DIR "TARGETS" [cmake args...]: only these targets
  local dir=$1 targets=$2; shift 2
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    log "configuring $dir"
    cmake -S . -B "$dir" -DCMAKE_CXX_COMPILER_LAUNCHER=ccache "$@" >/dev/null
  fi
  log "building $targets in $dir"
  # shellcheck disable=SC2086
  if ! cmake --build "$dir" -j "$JOBS" --target $targets >"$dir/build.log" 2>&1; then
    grep -E "error|Error" "$dir/build.log" | head -40 >&2
    log "build failed: see $dir/build.log"; exit 1
  fi
}

# ThreadSanitizer over what shares memory between threads by design: the tile cache (its decoder
# threads, publication under the frame lock), streamed frames and the node cache's background
# opens. Only the three test binaries that hold those tests are built; no viewer. oneTBB runs
# serially in these binaries (tests/tbb_process.cpp says why), so what TSAN checks is the
# project's own threads; tests/tsan.supp lists what is not instrumented.
run_tsan() {
  configure_and_build_targets build-tsan "occ_test_maps occ_test_render occ_test_tour" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    -DCMAKE_CXX_FLAGS=-fsanitize=thread -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread \
    -DOCC_BUILD_VIEWER=OFF
  log "ThreadSanitizer: the tile cache, streamed frames, the node cache"
  local opts="halt_on_error=1 second_deadlock_stack=1 suppressions=$ROOT/tests/tsan.supp"
  TSAN_OPTIONS=$opts build-tsan/tests/occ_test_maps \
    --gtest_filter='TileCache.*:TileUse.*:TiledMap.*:-TiledMapBench.*'
  TSAN_OPTIONS=$opts build-tsan/tests/occ_test_render \
    --gtest_filter='StreamedMap.*:StreamedMapStress.*'
  TSAN_OPTIONS=$opts build-tsan/tests/occ_test_tour \
    --gtest_filter='NodeCache.*:Session*.*:TourScale.*'
}

configure_and_build build -DCMAKE_BUILD_TYPE=Release

case "$ACTION" in
  build) ;;
  demo)
    cmake --build build --target demo_maps >/dev/null
    log "playing the house tour: tours/house/walk.yaml"
    build/occ play tours/house/walk.yaml --out out/house --contact-sheet out/house/contact-sheet.png
    log "frames and snapshots in out/house/, overview in out/house/contact-sheet.png"
    ;;
  test)
    cd build && ctest --output-on-failure -j "$JOBS" --timeout 300
    ;;
  sanitize)
    # -O1 -g1 (line tables only): the sanitizers' usual level, and the ray caster's many
    # instantiations compile in a fraction of the time and memory of -O2 -g.
    configure_and_build build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" -DOCC_SANITIZE=ON
    cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
      LSAN_OPTIONS="suppressions=$ROOT/tests/lsan.supp:print_suppressions=0" \
      ctest --output-on-failure -j "$JOBS" --timeout 900
    cd "$ROOT"
    run_tsan
    ;;
  tsan) run_tsan ;;
  *) log "unknown action '$ACTION' (build | demo | test | sanitize | tsan)"; exit 2 ;;
esac
