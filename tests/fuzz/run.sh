#!/bin/bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for a while.
#
#   tests/fuzz/run.sh [-j JOBS] TARGET... SECONDS     e.g. tests/fuzz/run.sh fuzz_record 60
#   tests/fuzz/run.sh all SECONDS                     every target, JOBS at a time
#
# Each target starts from its committed seed corpus (tests/fuzz/corpus/TARGET) and the
# regression inputs (tests/fixtures/regress/TARGET); new inputs it finds go to a scratch corpus
# under the build folder (build-fuzz/corpus/TARGET, kept between runs), never into the tree.
# A crash, leak, timeout (a run of one input over 10 s) or out-of-memory (over 2 GB) stops the
# target; its input is saved as build-fuzz/artifacts/TARGET/crash-... and the script exits 1
# after the other targets have run. Environment: EQ_FUZZ_BUILD (default build-fuzz),
# CXX (default clang++).
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=${EQ_FUZZ_BUILD:-$src/build-fuzz}
jobs=$(nproc 2>/dev/null || echo 2)
if [ "${1:-}" = "-j" ]; then
  jobs=$2
  shift 2
fi
if [ $# -lt 2 ]; then
  echo "usage: tests/fuzz/run.sh [-j JOBS] TARGET... SECONDS (or: all SECONDS)" >&2
  exit 2
fi
seconds=${!#}
case $seconds in
  '' | *[!0-9]*)
    echo "run.sh: SECONDS must be a whole number, not '$seconds'" >&2
    exit 2
    ;;
esac
targets=("${@:1:$#-1}")
if [ "${targets[*]}" = all ]; then
  targets=()
  for file in "$src"/tests/fuzz/fuzz_*.cpp; do
    targets+=("$(basename "$file" .cpp)")
  done
fi
for target in "${targets[@]}"; do
  if [ ! -f "$src/tests/fuzz/$target.cpp" ]; then
    echo "run.sh: no fuzz target '$target' (tests/fuzz/$target.cpp)" >&2
    exit 2
  fi
done

if [ ! -f "$build/CMakeCache.txt" ]; then
  generator=()
  if command -v ninja >/dev/null; then  # deps: optional (else the Makefile generator)
    generator=(-G Ninja)
  fi
  cmake -S "$src" -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER="${CXX:-clang++}" \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEQ_FUZZ=ON -DEQ_BUILD_TESTS=OFF
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

# Runs one target; its summary line (or its log's end on a finding) goes to $build/artifacts/
# TARGET.result, and the file TARGET.failed marks a finding.
fuzz_one() {
  local target=$1
  local corpus=$build/corpus/$target artifacts=$build/artifacts/$target
  mkdir -p "$corpus" "$artifacts"
  rm -f "$build/artifacts/$target.failed"
  local seeds=("$src/tests/fuzz/corpus/$target")
  if [ -d "$src/tests/fixtures/regress/$target" ]; then
    seeds+=("$src/tests/fixtures/regress/$target")
  fi
  local dict=()
  case $target in
    fuzz_record | fuzz_action_schema | fuzz_json_lines) dict=(-dict="$src/tests/fuzz/json.dict") ;;
    fuzz_frame_reader | fuzz_decode_image) dict=(-dict="$src/tests/fuzz/image.dict") ;;
  esac
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/tests/fuzz/$target" "$corpus" "${seeds[@]}" "${dict[@]}" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -artifact_prefix="$artifacts/" -print_final_stats=1 >"$build/artifacts/$target.log" 2>&1; then
    { grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)|^#[0-9]+ *DONE" \
      "$build/artifacts/$target.log" | tr '\n' ' ' || true; echo; } >"$build/artifacts/$target.result"
  else
    { echo "run.sh: $target FAILED; the log's end (all of it in $build/artifacts/$target.log):"
      tail -n 40 "$build/artifacts/$target.log"; } >"$build/artifacts/$target.result"
    touch "$build/artifacts/$target.failed"
  fi
}

# JOBS targets at a time (each libFuzzer process is one thread); results in the targets' order.
mkdir -p "$build/artifacts"
running=0
for target in "${targets[@]}"; do
  echo "run.sh: $target for $seconds s"
  fuzz_one "$target" &
  running=$((running + 1))
  if [ "$running" -ge "$jobs" ]; then
    wait -n || true
    running=$((running - 1))
  fi
done
wait
failed=()
for target in "${targets[@]}"; do
  if [ -f "$build/artifacts/$target.failed" ]; then
    cat "$build/artifacts/$target.result" >&2
    failed+=("$target")
  else
    echo "$target: $(cat "$build/artifacts/$target.result")"
  fi
done
if [ ${#failed[@]} -ne 0 ]; then
  echo "run.sh: findings in: ${failed[*]} (inputs under $build/artifacts/)" >&2
  exit 1
fi
echo "run.sh: no findings in ${targets[*]}"
