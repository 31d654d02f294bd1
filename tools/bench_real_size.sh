#!/usr/bin/env bash
# Real-size maps: `occ convert` of a W x W/2 float panorama (default 16384 x 8192: tours/outdoors/
# source/courtyard.exr resized with oiiotool at run time, never committed) to cross at its own delta
# at the default --memory, `occ info` of the map, and a W/2 x W/4 8-bit JPEG of it to a tiled cross
# pyramid: wall time, CPU (user + system) and peak RSS (/usr/bin/time -v), medians of RUNS, the
# files' sizes and the load average. With --before OTHER/occ (e.g. main's build) the same for that
# binary, side by side; a command that fails is shown with its message.
#   tools/bench_real_size.sh [--occ BUILD/occ] [--before OTHER/occ] [--runs N] [--width W] [--keep DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
occ=build/occ before="" runs=3 width=16384 keep=""
while [ $# -gt 0 ]; do
  case $1 in
    --occ) occ=$2; shift 2 ;;
    --before) before=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --width) width=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    --help|-h) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_real_size.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -x /usr/bin/time ] || { echo "bench_real_size.sh: /usr/bin/time is missing (Debian: apt-get install time)" >&2; exit 1; }
dir=${keep:-$(mktemp -d)}
mkdir -p "$dir"
[ -n "$keep" ] || trap 'rm -rf "$dir"' EXIT
pano=$dir/pano$width.exr
[ -f "$pano" ] || oiiotool tours/outdoors/source/courtyard.exr --resize "${width}x$((width / 2))" -d float \
  --compression zip -o "$pano"
jpeg=$dir/pano$((width / 2)).jpg
[ -f "$jpeg" ] || oiiotool tours/outdoors/source/courtyard.exr --resize "$((width / 2))x$((width / 4))" \
  --colorconvert linear sRGB -d uint8 -o "$jpeg"
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# run NAME CMD...: RUNS times under /usr/bin/time -v; prints the medians of wall, CPU and peak RSS,
# or the error.
run() {
  local name=$1 out=$dir/$1; shift
  : >"$out.wall"; : >"$out.rss"; : >"$out.cpu"
  for _ in $(seq "$runs"); do
    if ! /usr/bin/time -v "$@" >"$out.stdout" 2>"$out.time"; then
      echo "fails: $(grep -v '^\s' "$out.time" | grep -v 'Command exited' | head -1)"; return
    fi
    # h:mm:ss or m:ss.ss
    sed -nE 's/.*Elapsed \(wall clock\) time.*: ([0-9:.]+)$/\1/p' "$out.time" |
      awk '{n = split($1, a, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + a[i]; print s}' >>"$out.wall"
    sed -nE 's/.*Maximum resident set size \(kbytes\): ([0-9]+)/\1/p' "$out.time" | awk '{printf "%.0f\n", $1 / 1024}' >>"$out.rss"
    sed -nE 's/.*(User|System) time \(seconds\): ([0-9.]+)/\2/p' "$out.time" | paste -sd+ | bc >>"$out.cpu"
  done
  echo "$(median <"$out.wall") s wall ($(paste -sd' ' "$out.wall")), $(median <"$out.cpu") s CPU, $(median <"$out.rss") MiB"
}
printf "panorama %s: %d x %d, %.1f MiB\n" "$pano" "$width" $((width / 2)) "$(echo "$(stat -c %s "$pano") / 1048576" | bc -l)"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for bin in $before "$occ"; do
  [ -x "$bin" ] || { echo "bench_real_size.sh: $bin is not built" >&2; exit 1; }
  tag=$(echo "$bin" | tr '/' '_')
  echo "== $bin"
  echo "convert:  $(run "$tag.convert" "$bin" convert "$pano" "$dir/$tag.exr")"
  if [ -f "$dir/$tag.exr" ]; then
    printf "map:      %.1f MiB\n" "$(echo "$(stat -c %s "$dir/$tag.exr") / 1048576" | bc -l)"
    echo "info:     $(run "$tag.info" "$bin" info "$dir/$tag.exr")"
  fi
  if [ -f "$dir/$tag.info.stdout" ]; then
    grep -E 'tiled|statistics|luminance' "$dir/$tag.info.stdout" | sed 's/^/          /' || true
  fi
  echo "jpeg:     $(run "$tag.jpeg" "$bin" convert "$jpeg" "$dir/$tag.jpeg.exr")"
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
