#!/usr/bin/env bash
# Whole-pipeline benchmarks of eq-tools: start-up latency and stream throughput, printed as a
# table. Usage: bench/run.sh [BUILD_DIR]   (make bench runs it after building)
# Inputs are made here from Debian's python3-skimage photos (no downloads). Figures are medians
# on this machine; these machines are noisy, so compare rows of one run, not runs.
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
data=/usr/lib/python3/dist-packages/skimage/data
[ -f "$data/astronaut.png" ] || { echo "bench: python3-skimage is needed (scripts/setup-deps --test)" >&2; exit 2; }

"$py" "$here/make_inputs.py" "$data" "$work"

# median of N wall-clock runs of a command, in milliseconds
median_ms() {
  local n=$1; shift
  local times=()
  for _ in $(seq "$n"); do
    local t0 t1
    t0=$(date +%s%N); "$@" > /dev/null; t1=$(date +%s%N)
    times+=($(( (t1 - t0) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.2f", a[int((NR+1)/2)]/1000}'
}

row() { printf '%-52s %12s %12s\n' "$1" "$2" "$3"; }
row "job" "median" "rate"
row "---" "------" "----"

ms=$(median_ms 21 "$build/eq-canon" -t "$work/t.json" "$work/photo224.png")
row "eq-canon, one 224x224 PNG photo, whole process" "$ms ms" "-"
ms=$(median_ms 21 /bin/true)
row "/bin/true (process floor)" "$ms ms" "-"

for stream in photos224.png photos224.pam gray28.pam; do
  frames=$(cat "$work/$stream.count")
  bytes=$(stat -c %s "$work/$stream")
  for g in C4 D4; do
    ms=$(median_ms 5 sh -c "'$build/eq-canon' -g $g '$work/$stream' > /dev/null")
    fps=$(awk -v f="$frames" -v m="$ms" 'BEGIN {printf "%.0f frames/s", f / (m / 1000)}')
    mbs=$(awk -v b="$bytes" -v m="$ms" 'BEGIN {printf "%.0f MB/s", b / 1e6 / (m / 1000)}')
    row "eq-canon -g $g, $stream ($frames frames)" "$ms ms" "$fps"
    row "" "" "$mbs"
  done
  ms=$(median_ms 5 sh -c "'$build/eq-canon' -g C1 '$work/$stream' > /dev/null")
  fps=$(awk -v f="$frames" -v m="$ms" 'BEGIN {printf "%.0f frames/s", f / (m / 1000)}')
  row "eq-canon -g C1 (decode + encode floor), $stream" "$ms ms" "$fps"
done

if [ -x "$build/bench/eq_bench" ]; then
  echo
  "$build/bench/eq_bench" --benchmark_min_time=0.2
fi
