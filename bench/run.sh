#!/usr/bin/env bash
# Whole-pipeline benchmarks of eq-tools against their floor and the Python way, in one run,
# printed as a table. Usage: bench/run.sh [BUILD_DIR]   (make bench builds, then runs this)
#
# Rows: the latency of one eq-canon process on one 224x224 PNG photo; the throughput of
# eq-canon (built-in scorer, C4) on 224x224 photo streams (PNG, PAM), Fashion-MNIST test
# digits (PNG, PAM) and a record stream of 320x160 RGB images with height maps, on 1 and 2
# threads; the ONNX CNN scorer on Fashion-MNIST digits (examples/fashion-mnist/cnn.onnx, when
# it is there) and on the 224x224 photo streams (a small seeded CNN that bench/make_cnn.py
# writes into the work folder, when python3-torch is there); RSS at 100 and 100,000 frames; and
# the 2-thread speed-up in alternating runs beside what 2 cores give (two 1-thread copies); the
# e2cnn-like group network (bench/group_cnn.py) as TorchScript and ONNX beside torch and cv2.dnn.
# Columns: eq-canon; the floor (decode + encode alone, same reader and encoder: eq_floor, or
# eq-canon -g C1 for records); bench/reference.py (numpy + OpenCV's Python module; for the
# 224x224 CNN rows, "py=cv2.dnn" runs the same ONNX file with cv2.dnn and "py=torch" the same
# network and weights in torch, both with the pre-processing of cnn224.json). Every
# figure is a whole process, start-up included, as a user runs it (reference.py also prints
# the time of its work alone, imports excluded, on stderr).
# Inputs are made here from Debian's python3-skimage photos and dataset-fashion-mnist (no
# downloads). Figures are medians; these machines are noisy, so compare rows of one run.
# EQ_BENCH_RUNS (default 5) sets the number of runs per figure; EQ_BENCH_SCALE (default 1)
# scales the number of frames of every input (0.1 for a quick run on a busy machine).
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
runs=${EQ_BENCH_RUNS:-5}
data=/usr/lib/python3/dist-packages/skimage/data
[ -f "$data/astronaut.png" ] || { echo "bench: python3-skimage is needed (scripts/setup-deps --test)" >&2; exit 2; }
"$py" -c 'import cv2, numpy' 2>/dev/null || { echo "bench: python3-opencv and python3-numpy are needed" >&2; exit 2; }
canon="$build/eq-canon"
floor="$build/bench/eq_floor"
[ -x "$floor" ] || { echo "bench: $floor is missing (build the eq_floor target; needs libbenchmark-dev)" >&2; exit 2; }

echo "bench: making the inputs in $work ..." >&2
"$py" "$here/make_inputs.py" "$data" "$work"

now_ns() { date +%s%N; }
# seconds of one run of a shell command line
seconds_of() {
  local t0 t1
  t0=$(now_ns)
  bash -c "$1" >/dev/null
  t1=$(now_ns)
  awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.6f", (b - a) / 1e9}'
}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
# median seconds of $runs runs of a command line
median_seconds() {
  local i
  for i in $(seq "$runs"); do seconds_of "$1"; echo; done | median
}
rate() { awk -v n="$1" -v s="$2" 'BEGIN {printf "%.0f", n / s}'; }
mbs() { awk -v b="$1" -v s="$2" 'BEGIN {printf "%.0f", b / 1e6 / s}'; }

printf '%-40s %10s %8s %10s %10s %8s %8s\n' "job (frames)" "eq-canon" "MB/s" "floor" "python" "vs floor" "vs py"
printf '%-40s %10s %8s %10s %10s %8s %8s\n' "---" "frames/s" "" "frames/s" "frames/s" "" ""
row() {  # LABEL FRAMES BYTES CANON_S FLOOR_S PYTHON_S
  local c f p
  c=$(rate "$2" "$4")
  f=$([ -n "$5" ] && rate "$2" "$5" || echo -)
  p=$([ -n "$6" ] && rate "$2" "$6" || echo -)
  printf '%-40s %10s %8s %10s %10s %8s %8s\n' "$1" "$c" "$(mbs "$3" "$4")" "$f" "$p" \
    "$([ "$f" != - ] && awk -v c="$c" -v f="$f" 'BEGIN {printf "%.0f%%", 100 * c / f}' || echo -)" \
    "$([ "$p" != - ] && awk -v c="$c" -v p="$p" 'BEGIN {printf "%.1fx", c / p}' || echo -)"
}

for stream in photos224.png photos224.pam fashion.png fashion.pam; do
  [ -f "$work/$stream" ] || continue
  n=$(cat "$work/$stream.count")
  bytes=$(stat -c %s "$work/$stream")
  fl=$(median_seconds "'$floor' '$work/$stream'")
  for j in 1 2; do
    c=$(median_seconds "'$canon' -j $j -t '$work/t.jsonl' '$work/$stream'")
    p=$(median_seconds "'$py' '$here/reference.py' stream '$work/$stream' /dev/null /dev/null -j $j 2>/dev/null")
    row "$stream ($n), -j $j" "$n" "$bytes" "$c" "$([ $j = 1 ] && echo "$fl")" "$p"
  done
done

# Each run writes into a new folder, as a dataset run does: a rename over an existing file makes
# ext4 start writing the new file back at once (auto_da_alloc), which --overwrite reruns into
# one folder would pay and a first run does not.
rec="$work/rec"
n=$(cat "$rec/records.jsonl.count")
bytes=$(du -cb "$rec"/rgb/* "$rec"/depth/* | tail -n 1 | cut -f1)
args=(--records --image-field /image --image-field /height,interp=nearest -f /action/pick=pixel_point)
fresh="-O \$(mktemp -d -p '$work')"
fl=$(median_seconds "'$canon' -g C1 ${args[*]} $fresh '$rec/records.jsonl'")
for j in 1 2; do
  c=$(median_seconds "'$canon' -j $j ${args[*]} $fresh '$rec/records.jsonl'")
  p=$(median_seconds "'$py' '$here/reference.py' records '$rec/records.jsonl' '$rec' '$work/pyout' -j $j 2>/dev/null")
  row "320x160 RGB + height records ($n), -j $j" "$n" "$bytes" "$c" "$([ $j = 1 ] && echo "$fl")" "$p"
done

# 2 threads against 1 in alternating runs, next to what 2 cores give at the same moments (two
# 1-thread copies of the job at once against one alone, the ceiling of any 2-thread speed-up).
# The virtual CPUs of these machines do not keep one speed: one was seen at 60 % of the other
# for minutes, and the same 1-thread job varied by 25 % within an hour; timing the two side by
# side keeps that drift out of the ratio.
scaling() {  # LABEL COMMAND_J1 COMMAND_J2
  local i one two pair
  for i in $(seq "$runs"); do
    one=$(seconds_of "$2")
    two=$(seconds_of "$3")
    pair=$(seconds_of "$2 & $2; wait")
    awk -v a="$one" -v b="$two" -v p="$pair" 'BEGIN {printf "%.4f %.4f\n", a / b, 2 * a / p}'
  done >"$work/scaling"
  printf '%-40s %s\n' "$1" "$(cut -d' ' -f1 "$work/scaling" | median | awk '{printf "%.2fx", $1}') (2 cores: $(cut -d' ' -f2 "$work/scaling" | median | awk '{printf "%.2fx", $1}'))"
}
echo "2 threads vs 1, alternating runs (in brackets: two 1-thread copies at once vs one):"
scaling "320x160 RGB + height records ($n)" "'$canon' -j 1 ${args[*]} $fresh '$rec/records.jsonl'" \
  "'$canon' -j 2 ${args[*]} $fresh '$rec/records.jsonl'"
if [ -f "$work/photos224.png" ]; then
  scaling "photos224.png ($(cat "$work/photos224.png.count"))" \
    "'$canon' -j 1 -t '$work/t.jsonl' '$work/photos224.png'" \
    "'$canon' -j 2 -t '$work/t2.jsonl' '$work/photos224.png'"
fi

model="$src/examples/fashion-mnist/cnn.onnx"
if [ ! -f "$model" ] || [ ! -f "$work/fashion.pam" ]; then
  echo "(no ONNX CNN row: examples/fashion-mnist/cnn.onnx is not there)"
elif ! "$canon" -m "onnx:$model" "$work/fashion.pam" >/dev/null 2>"$work/onnx.err"; then
  echo "(no ONNX CNN row: eq-canon -m onnx: failed: $(head -n 1 "$work/onnx.err"))"
else
  n=$(cat "$work/fashion.pam.count")
  bytes=$(stat -c %s "$work/fashion.pam")
  for j in 1 2; do
    c=$(median_seconds "'$canon' -j $j -m 'onnx:$model' '$work/fashion.pam'")
    p=$([ $j = 1 ] && median_seconds "'$py' '$here/reference.py' cnn '$work/fashion.pam' /dev/null /dev/null '$model' dnn 2>/dev/null" || true)
    row "ONNX CNN, fashion.pam ($n), -j $j" "$n" "$bytes" "$c" "" "$p"
  done
fi

# The 224x224 CNN (bench/make_cnn.py: random seeded weights, about 20 M multiply-adds per C4
# orbit), eq-canon -m onnx: against reference.py cnn with cv2.dnn and with torch.
if ! "$py" -c 'import torch' 2>/dev/null; then
  echo "(no ONNX CNN 224x224 rows: python3-torch is not importable; bench/make_cnn.py needs it)"
elif ! "$py" "$here/make_cnn.py" "$work" >/dev/null 2>"$work/cnn224.err"; then
  echo "(no ONNX CNN 224x224 rows: bench/make_cnn.py failed: $(tail -n 1 "$work/cnn224.err"))"
elif ! "$canon" -m "onnx:$work/cnn224.onnx:$work/cnn224.json" "$work/photo224.png" >/dev/null 2>"$work/onnx224.err"; then
  echo "(no ONNX CNN 224x224 rows: eq-canon -m onnx: failed: $(head -n 1 "$work/onnx224.err"))"
else
  echo "ONNX CNN 224x224 (bench/make_cnn.py), eq-canon -m onnx: vs reference.py cnn (py= the python column):"
  spec="onnx:$work/cnn224.onnx:$work/cnn224.json"
  for stream in photos224.png photos224.pam; do
    [ -f "$work/$stream" ] || continue
    n=$(cat "$work/$stream.count")
    bytes=$(stat -c %s "$work/$stream")
    for j in 1 2; do
      c=$(median_seconds "'$canon' -j $j -m '$spec' -t '$work/t.jsonl' '$work/$stream'")
      for kind in dnn torch; do
        p=$(median_seconds "'$py' '$here/reference.py' cnn '$work/$stream' /dev/null /dev/null '$work/cnn224.onnx' $kind '$work/cnn224.json' -j $j 2>/dev/null")
        row "$stream ($n), -j $j, py=$([ $kind = dnn ] && echo cv2.dnn || echo torch)" "$n" "$bytes" "$c" "" "$p"
      done
    done
  done
fi

# Group networks (issue 15): the e2cnn-like network of bench/group_cnn.py (three 5x5 layers of
# 8 regular fields, C4 and C8), fed at 64x64 and at the 224x224 canvas, one forward pass of the
# canvas per frame. Per-frame milliseconds, start-up and load excluded: eq-score's are
# (time of N frames - time of 1 frame) / (N - 1), whole processes (N = 120 at 64x64, 36 at the
# canvas: libtorch's load varies by 0.1 to 0.3 s between processes here, which 12 frames of the
# canvas did not outweigh: one such run gave 78 ms for a 34 ms frame); group_cnn.py time's are the
# median over frames of canvas + pre-processing + forward pass, decoding excluded, with torch
# (torch.jit.load of the same .pt file) and cv2.dnn (the same .onnx file). "-j 2" is two
# eq-score workers of one intra-op thread each (2 frames at once; ms per frame of throughput)
# against torch and cv2.dnn on 2 intra-op threads. The load column: eq-score's first frame
# minus the built-in scorer's (plug-in and libtorch's ~285 libraries, model, probe, one frame)
# against torch.jit.load alone and Python's import torch (which is where libtorch is loaded).
if ! "$py" -c 'import torch' 2>/dev/null; then
  echo "(no group network rows: python3-torch is not importable)"
elif [ ! -f "$build/plugins/eq_torch.so" ]; then
  echo "(no group network rows: the TorchScript plug-in $build/plugins/eq_torch.so was not built)"
else
  score="$build/eq-score"
  "$py" "$here/group_cnn.py" make "$work/group" 2>/dev/null
  "$py" - "$work/photos224.pam" "$work/group" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
frames, pos = [], 0
while pos < len(data):
    end = data.index(b"ENDHDR\n", pos) + 7
    head = dict(l.split(b" ", 1) for l in data[pos:end].split(b"\n")[1:-2])
    end += int(head[b"WIDTH"]) * int(head[b"HEIGHT"]) * int(head[b"DEPTH"])
    frames.append(data[pos:end])
    pos = end
for name, n in (("one", 1), ("many64", 120), ("many224", 36)):
    with open(f"{sys.argv[2]}/{name}.pam", "wb") as f:
        f.write(b"".join((frames * 24)[:n]))
PY
  printf '%-30s %7s %7s %7s %7s %8s  %s\n' "group network, ms per frame" "eq ts" "eq onnx" "torch" "cv2.dnn" "ts/torch" "load: eq ts / torch.jit.load / import torch"
  base1=$(median_seconds "'$score' '$work/group/one.pam'")
  for net in e2c4_64 e2c8_64 e2c4_canvas e2c8_canvas; do
    many=$work/group/$([ "${net#*_}" = 64 ] && echo many64 || echo many224).pam
    n=$([ "${net#*_}" = 64 ] && echo 120 || echo 36)
    g=C${net:3:1}
    for j in 1 2; do
      eq_ms() {  # SCORER: per-frame ms of eq-score -j $j
        local t1 tn
        t1=$(median_seconds "'$score' -g $g -j $j -m '$1' '$work/group/one.pam'")
        tn=$(median_seconds "'$score' -g $g -j $j -m '$1' '$many'")
        awk -v a="$t1" -v b="$tn" -v n="$n" 'BEGIN {printf "%.1f", 1000 * (b - a) / (n - 1)}'
        echo " $t1"
      }
      read -r ts ts1 < <(eq_ms "torchscript:$work/group/$net.pt:$work/group/$net.json")
      read -r ox ox1 < <(eq_ms "onnx:$work/group/$net.onnx:$work/group/$net.json")
      read -r _ timport _ tload _ tms < <("$py" "$here/group_cnn.py" time "$many" "$work/group/$net.pt" "$work/group/$net.json" "$j" 2>/dev/null)
      read -r _ _ _ dload _ dms < <("$py" "$here/group_cnn.py" time "$many" "$work/group/$net.onnx" "$work/group/$net.json" "$j" 2>/dev/null)
      load=$(awk -v a="$ts1" -v b="$base1" 'BEGIN {printf "%.0f", 1000 * (a - b)}')
      printf '%-30s %7s %7s %7.1f %7.1f %7.2fx  %s / %.0f / %.0f ms\n' "$net ($g), -j $j" "$ts" "$ox" "$tms" "$dms" \
        "$(awk -v a="$ts" -v b="$tms" 'BEGIN {print a / b}')" "$load" "$tload" "$timport"
    done
  done
  # The load, apart (bench/torch_load_bench.cpp, in one process): libtorch (the plug-in's
  # dlopen, once per process) against Python's import torch, and one model, the plug-in loaded
  # (torch::jit::load, eval, freeze) against torch.jit.load of the same file.
  if [ -x "$build/bench/eq_bench" ]; then
    for net in e2c4_64 e2c8_64; do
      read -r _ timport _ tload _ _ < <("$py" "$here/group_cnn.py" time "$work/group/one.pam" "$work/group/$net.pt" "$work/group/$net.json" 1 2>/dev/null)
      EQ_BENCH_TORCHSCRIPT=$work/group/$net.pt "$build/bench/eq_bench" --benchmark_filter=Torch \
        --benchmark_format=csv 2>/dev/null >"$work/load.csv" || true
      plugin_ms=$(awk -F, '/BM_TorchPluginLoad/ {printf "%.0f", $3}' "$work/load.csv")  # in ms
      model_ms=$(awk -F, '/BM_TorchScriptModelLoad/ {printf "%.1f", $3}' "$work/load.csv")
      printf '%-30s libtorch %s ms (import torch %.0f ms); model %s ms (torch.jit.load %.1f ms)\n' \
        "load apart, $net" "${plugin_ms:-?}" "$timport" "${model_ms:-?}" "$tload"
    done
  fi
fi

echo
# With hyperfine (scripts/setup-deps --bench) the processes are timed without a shell around
# them (-N): a bash -c costs a few milliseconds here, as much as the floor being measured.
if command -v hyperfine >/dev/null; then
  echo "Latency of one whole process on one 224x224 PNG photo (hyperfine -N, median of 50 runs):"
else
  echo "Latency of one whole process on one 224x224 PNG photo (median of 50 runs, bash -c included):"
fi
lat() {
  local i
  if command -v hyperfine >/dev/null; then
    hyperfine -N -w 5 -r 50 --export-json "$work/lat.json" "$1" >/dev/null 2>&1
    "$py" -c 'import json, sys; print("%.1f ms" % (1000 * json.load(open(sys.argv[1]))["results"][0]["median"]))' "$work/lat.json"
    return
  fi
  for i in $(seq 50); do seconds_of "$1"; echo; done | median | awk '{printf "%.1f ms", $1 * 1000}'
}
printf '  %-44s %s\n' "eq-canon -t t.json photo.png > canon.png" "$(lat "$canon -t $work/t.json $work/photo224.png")"
printf '  %-44s %s\n' "eq-canon --version (libraries loaded, no work)" "$(lat "$canon --version")"
printf '  %-44s %s\n' "/bin/true (process floor)" "$(lat /bin/true)"
printf '  %-44s %s\n' "python3 reference.py one (median of 5)" \
  "$(for i in 1 2 3 4 5; do seconds_of "'$py' '$here/reference.py' one '$work/photo224.png' /dev/null /dev/null 2>/dev/null"; echo; done | median | awk '{printf "%.1f ms", $1 * 1000}')"

echo
echo "Memory (maximum RSS of eq-canon -j 2 on 28x28 PAM streams):"
"$py" - "$work" <<'PY'
import sys
digit = b"P7\nWIDTH 28\nHEIGHT 28\nDEPTH 1\nMAXVAL 255\nTUPLTYPE GRAYSCALE\nENDHDR\n" + bytes(range(256)) * 3 + bytes(16)
for n in (100, 100000):
    with open(f"{sys.argv[1]}/rss{n}.pam", "wb") as f:
        f.write(digit * n)
PY
for n in 100 100000; do
  kb=$(/usr/bin/time -f %M "$canon" -j 2 "$work/rss$n.pam" 2>&1 >/dev/null | tail -n 1)
  printf '  %-44s %s MB\n' "$n frames" "$(awk -v k="$kb" 'BEGIN {printf "%.1f", k / 1024}')"
done

if [ -x "$build/bench/eq_bench" ]; then
  echo
  "$build/bench/eq_bench" --benchmark_min_time=0.2
fi
