#!/usr/bin/env bash
# eq-dataset against the Python way (bench/dataset_reference.py: h5py, a TFRecord reader on
# python3-protobuf and python3-crc32c, numpy, OpenCV's Python module), in one run, and where
# eq-dataset's time goes. Usage: bench/dataset.sh [BUILD_DIR]
#
# Inputs, made here (nothing downloaded): a LIBERO-layout HDF5 file of 50 demos x 150 steps x
# two 128x128 RGB cameras (contiguous datasets, as LIBERO's create_dataset.py writes), and the
# same content as RLDS episodes in 4 TFRecord shards of PNG steps. The job: the agent view
# canonicalized (C4, the built-in moments scorer), the wrist view turned alike, the step actions
# mapped with examples/libero_{hdf5_,}step.schema.json, the transform records written.
# Rows: steps per second of whole processes (start-up included) on 1 and 2 threads (-j; the
# reference's -j is worker processes), eq-dataset against the reference, medians of
# EQ_BENCH_RUNS runs (default 3; the reference runs once, EQ_BENCH_PY_RUNS). Then, when perf is
# there, a profile of each format on 1 thread (the HDF5 file, the first shard), its time split
# into image decode, turn, encode, scorer, file format (HDF5, TFRecord and protobuf) and the
# rest (below).
# Then the floor (build/bench/eq_dataset_floor, bench/dataset_floor.cpp) on 1 thread: for rlds
# the same shards' PNG decode and encode alone (same codec and level), for hdf5 the same
# hyperslabs read and written alone (same settings), timed around that work only, against
# eq-dataset's whole processes of the table; medians of EQ_BENCH_RUNS runs each, alternating.
# Then the PNG levels of --png-level on the first shard: bytes per image, the codec alone, and
# eq-dataset rlds -j 1 (one run per level). Then, when perf is there, a profile (below).
# EQ_BENCH_DEMOS (default 50) scales the input for a quick run; EQ_BENCH_WORK puts the work
# folder (about 3 GB at full size) somewhere else than $TMPDIR.
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
py=/usr/bin/python3
runs=${EQ_BENCH_RUNS:-3}
py_runs=${EQ_BENCH_PY_RUNS:-1}
demos=${EQ_BENCH_DEMOS:-50}
steps_per_demo=150
tool="$build/eq-dataset"
floor="$build/bench/eq_dataset_floor"
[ -x "$tool" ] || { echo "bench/dataset.sh: $tool is missing (build the eq-dataset target)" >&2; exit 2; }
[ -x "$floor" ] || { echo "bench/dataset.sh: $floor is missing (build the eq_dataset_floor target)" >&2; exit 2; }
for format in hdf5 rlds; do
  "$tool" --list-formats | grep -qx "$format" ||
    { echo "bench/dataset.sh: eq-dataset was built without $format" >&2; exit 2; }
done
"$py" -c 'import cv2, numpy, h5py, google.protobuf, crc32c' 2>/dev/null || {
  echo "bench/dataset.sh: python3-opencv, -numpy, -h5py, -protobuf and -crc32c are needed (scripts/setup-deps --bench)" >&2
  exit 2
}
command -v protoc >/dev/null || { echo "bench/dataset.sh: protoc is needed" >&2; exit 2; }
work=$(mktemp -d -p "${EQ_BENCH_WORK:-${TMPDIR:-/tmp}}")
trap 'rm -rf "$work"' EXIT

mkdir "$work/py"
protoc --python_out="$work/py" -I "$src/lib/eq/dataset/proto" \
  "$src"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto
echo "bench/dataset.sh: making $demos demos x $steps_per_demo steps in $work ..." >&2
"$py" "$here/dataset_reference.py" make "$work/py" "$work/in" "$demos" "$steps_per_demo" 128 4
steps=$((demos * steps_per_demo))
shards=("$work"/in/rlds/libero_bench-train.tfrecord-*)
hdf5_args=(hdf5 -i obs/agentview_rgb -i obs/eye_in_hand_rgb -s "$src/examples/libero_hdf5_step.schema.json")
rlds_args=(rlds -i steps/observation/image -i steps/observation/wrist_image -s "$src/examples/libero_step.schema.json")

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
# "WALL CPU": the median wall seconds and the median CPU seconds (user + system, children
# included) of N runs of a command line, each into a new empty output folder $out (removed
# after the run, so that the disk does not fill).
median_seconds() {  # N COMMAND
  local i
  for i in $(seq "$1"); do
    out=$(mktemp -d -p "$work")
    TIMEFORMAT='%R %U %S'
    { time out="$out" bash -c "$2" >/dev/null 2>"$work/err"; } 2>"$work/time" ||
      { cat "$work/err" >&2; exit 1; }
    rm -rf "$out"
    awk '{printf "%s %.3f\n", $1, $2 + $3}' "$work/time"
  done >"$work/times"
  echo "$(cut -d' ' -f1 "$work/times" | median) $(cut -d' ' -f2 "$work/times" | median)"
}
rate() { awk -v n="$1" -v s="$2" 'BEGIN {printf "%.0f", n / s}'; }

# Wall: steps per second of the whole process; CPU: steps per CPU second (user + system), the
# figure that load from other processes on the machine disturbs least.
printf '%-16s %11s %11s %7s %11s %11s %7s\n' "job" "eq-dataset" "python" "vs py" "eq-dataset" "python" "vs py"
printf '%-16s %11s %11s %7s %11s %11s %7s\n' "($steps steps)" "steps/s" "steps/s" "" "steps/cpu-s" "steps/cpu-s" ""
for format in hdf5 rlds; do
  if [ "$format" = hdf5 ]; then
    eq_cmd="'$tool' ${hdf5_args[*]} -O \"\$out\" '$work/in/libero.hdf5'"
    py_cmd="'$py' '$here/dataset_reference.py' hdf5 '$work/in/libero.hdf5' \"\$out/libero.hdf5\""
  else
    eq_cmd="'$tool' ${rlds_args[*]} -O \"\$out\" ${shards[*]}"
    py_cmd="'$py' '$here/dataset_reference.py' rlds '$work/py' \"\$out\" ${shards[*]}"
  fi
  for j in 1 2; do
    median_seconds "$runs" "$eq_cmd -j $j" >"$work/eq.m"
    median_seconds "$py_runs" "$py_cmd -j $j" >"$work/py.m"
    read -r c_wall c_cpu <"$work/eq.m"
    read -r p_wall p_cpu <"$work/py.m"
    printf '%-16s %11s %11s %7s %11s %11s %7s\n' "$format, -j $j" \
      "$(rate "$steps" "$c_wall")" "$(rate "$steps" "$p_wall")" \
      "$(awk -v c="$c_wall" -v p="$p_wall" 'BEGIN {printf "%.1fx", p / c}')" \
      "$(rate "$steps" "$c_cpu")" "$(rate "$steps" "$p_cpu")" \
      "$(awk -v c="$c_cpu" -v p="$p_cpu" 'BEGIN {printf "%.1fx", p / c}')"
  done
done

# The floor: eq-dataset -j 1 and the floor program, alternating, EQ_BENCH_RUNS times each.
# "WALL CPU" medians: eq-dataset's whole process (user + system), the floor's timed work.
floor_against() {  # FORMAT: prints the row
  local format=$1 i
  : >"$work/eq.t"
  : >"$work/floor.t"
  for i in $(seq "$runs"); do
    out=$(mktemp -d -p "$work")
    TIMEFORMAT='%R %U %S'
    if [ "$format" = hdf5 ]; then
      { time "$tool" "${hdf5_args[@]}" -j 1 -O "$out" "$work/in/libero.hdf5" >/dev/null 2>"$work/err"; } 2>"$work/time" ||
        { cat "$work/err" >&2; exit 1; }
      "$floor" hdf5 -i obs/agentview_rgb -i obs/eye_in_hand_rgb "$work/in/libero.hdf5" "$out/floor.hdf5" >>"$work/floor.t"
    else
      { time "$tool" "${rlds_args[@]}" -j 1 -O "$out" "${shards[@]}" >/dev/null 2>"$work/err"; } 2>"$work/time" ||
        { cat "$work/err" >&2; exit 1; }
      "$floor" rlds -i steps/observation/image -i steps/observation/wrist_image "${shards[@]}" >>"$work/floor.t"
    fi
    rm -rf "$out"
    awk '{printf "%s %.3f\n", $1, $2 + $3}' "$work/time" >>"$work/eq.t"
  done
  local e_wall e_cpu f_wall f_cpu
  e_wall=$(cut -d' ' -f1 "$work/eq.t" | median)
  e_cpu=$(cut -d' ' -f2 "$work/eq.t" | median)
  f_wall=$(awk '{print $3}' "$work/floor.t" | median)
  f_cpu=$(awk '{print $5}' "$work/floor.t" | median)
  printf '%-16s %11s %11s %8s %11s %11s %8s\n' "$format, -j 1" \
    "$(rate "$steps" "$e_wall")" "$(rate "$steps" "$f_wall")" \
    "$(awk -v e="$e_wall" -v f="$f_wall" 'BEGIN {printf "%.2f", f / e}')" \
    "$(rate "$steps" "$e_cpu")" "$(rate "$steps" "$f_cpu")" \
    "$(awk -v e="$e_cpu" -v f="$f_cpu" 'BEGIN {printf "%.2f", f / e}')"
}
echo
echo "The floor: rlds the shards' PNG decode + encode alone, hdf5 the steps' hyperslabs read and"
echo "written alone (bench/dataset_floor.cpp, the timed work only), against eq-dataset's whole process"
printf '%-16s %11s %11s %8s %11s %11s %8s\n' "job" "eq-dataset" "floor" "of floor" "eq-dataset" "floor" "of floor"
printf '%-16s %11s %11s %8s %11s %11s %8s\n' "($steps steps)" "steps/s" "steps/s" "" "steps/cpu-s" "steps/cpu-s" ""
floor_against hdf5
floor_against rlds

# --png-level on the first shard: the encoded size, the codec alone, eq-dataset -j 1.
first_steps=$("$floor" rlds -i steps/observation/image "${shards[0]}" | cut -d' ' -f1)
echo
echo "--png-level on the first shard ($first_steps steps, 2 images a step of $((128 * 128 * 3)) bytes raw):"
printf '%-6s %12s %8s %14s %14s %14s\n' "level" "bytes/image" "of raw" "codec steps/s" "codec st/cpu-s" "eq-dataset st/s"
for level in 0 1 2 6 9; do
  read -r n _ f_wall _ f_cpu _ bytes _ < <("$floor" rlds --png-level "$level" \
    -i steps/observation/image -i steps/observation/wrist_image "${shards[0]}")
  out=$(mktemp -d -p "$work")
  TIMEFORMAT='%R'
  { time "$tool" "${rlds_args[@]}" --png-level "$level" -j 1 -O "$out" "${shards[0]}" >/dev/null 2>"$work/err"; } 2>"$work/time" ||
    { cat "$work/err" >&2; exit 1; }
  rm -rf "$out"
  printf '%-6s %12s %7s%% %14s %14s %14s\n' "$level" "$((bytes / (2 * n)))" \
    "$(awk -v b="$bytes" -v n="$n" 'BEGIN {printf "%.1f", 100 * b / (2 * n * 128 * 128 * 3)}')" \
    "$(rate "$n" "$f_wall")" "$(rate "$n" "$f_cpu")" "$(rate "$n" "$(cat "$work/time")")"
done

# Where the time goes: perf record with DWARF call graphs on 1 thread, and the inclusive share
# (perf report --children) of the functions that do each part of a step:
#   image decode       eq::io::decode_image (PNG or JPEG, libdeflate's or libjpeg's inflate)
#   image encode       eq::io::encode (PNG: Sub filter, libdeflate level 1)
#   turn               StepCanonicalizer::canonicalize less the scorer: the orbit elements the
#                      step's images are turned to, and their copies
#   scorer             MomentsScorer::score (the first image's moments)
#   HDF5 image I/O     H5Dread and H5Dwrite (the steps' hyperslabs; the float datasets too)
#   HDF5 copy          H5Ocopy (every other object of the file)
#   TFRecord, protobuf reading and CRCs, Example parse and serialize
#   rest               100 % less the above: the step documents and action schema (JSON),
#                      records, allocation, start-up
if ! command -v perf >/dev/null || ! perf record -o "$work/probe.data" true >/dev/null 2>&1; then
  echo "(no profile: perf is not installed or not allowed here)"
  exit 0
fi
profile() {  # FORMAT COMMAND...
  local format=$1
  shift
  out=$(mktemp -d -p "$work")
  perf record -q -F 499 --call-graph dwarf,16384 -o "$work/$format.data" "$@" -O "$out" \
    >/dev/null 2>&1
  rm -rf "$out"
  perf report -i "$work/$format.data" --children --sort sym --stdio -g none --percent-limit 0 \
    2>/dev/null | awk -v format="$format" '
    function take(name, bucket) {
      if (index(sym, name) == 1) { share[bucket] += total; return 1 }
      return 0
    }
    /^ *[0-9.]+% +[0-9.]+%/ {
      total = $1; sub("%", "", total); sym = $0; sub(/^[^]]*\] /, "", sym)
      take("eq::io::decode_image", "image decode") || take("eq::io::encode[", "image encode") ||
      take("eq::dataset::StepCanonicalizer::canonicalize", "canonicalize") ||
      take("eq::MomentsScorer::score", "scorer") ||
      take("H5Dread", "HDF5 image I/O") || take("H5Dwrite", "HDF5 image I/O") ||
      take("H5Ocopy", "HDF5 copy") ||
      take("eq::dataset::TfRecordReader::next", "TFRecord, protobuf") ||
      take("eq::dataset::TfRecordWriter::write", "TFRecord, protobuf") ||
      take("google::protobuf::MessageLite::ParseFromString", "TFRecord, protobuf") ||
      take("google::protobuf::MessageLite::SerializeToCodedStream", "TFRecord, protobuf")
    }
    END {
      share["turn"] = share["canonicalize"] - share["scorer"]
      n = split("image decode|image encode|turn|scorer|HDF5 image I/O|HDF5 copy|TFRecord, protobuf", order, "|")
      printf "%s, -j 1 (perf record --call-graph dwarf; inclusive shares):\n", format
      for (i = 1; i <= n; ++i) {
        b = order[i]
        if (share[b] > 0) { printf "  %6.1f%%  %s\n", share[b], b; sum += share[b] }
      }
      codec = share["image decode"] + share["image encode"] + share["turn"]
      printf "  %6.1f%%  rest\n", 100 - sum
      printf "  %6.1f%%  image decode + turn + encode\n", codec
      if (format == "hdf5")
        printf "  %6.1f%%  image read + turn + write (HDF5 image I/O + turn)\n", share["turn"] + share["HDF5 image I/O"]
    }'
}
profile hdf5 "$tool" "${hdf5_args[@]}" -j 1 "$work/in/libero.hdf5"
profile rlds "$tool" "${rlds_args[@]}" -j 1 "${shards[0]}"
