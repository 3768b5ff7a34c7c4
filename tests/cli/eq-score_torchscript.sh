#!/bin/bash
# TorchScript scorers and the probe from the command line, with the fixtures of
# tests/fixtures/torchscript (made by its make_fixtures.py): no tool links libtorch and only a
# torchscript: scorer loads it; eq-check scorer and eq-check canon pass the exactly equivariant
# C4 and D4 networks and, within the documented tolerance, the reference CNN on C8; the probe
# refuses the broken networks (activations in the wrong order, a non-square input, an ONNX
# ReduceMean that OpenCV miscomputes) with exit 2 and one line; blank and centred-disk frames tie
# for every shipped model fixture; -j 2 gives what -j 1 gives; every refusal is one line.
# Exits 77 when the TorchScript plug-in was not built (no libtorch-dev, or the sanitizer build).
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
ts=$src/tests/fixtures/torchscript
onnx=$src/tests/fixtures/onnx
data=/usr/lib/python3/dist-packages/skimage/data
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -f "$EQ_BIN/plugins/eq_torch.so" ] || { echo "skipped: the TorchScript plug-in eq_torch.so was not built"; exit 77; }
[ -r "$data/chelsea.png" ] || { echo "skipped: python3-skimage is not installed"; exit 77; }

# No tool links libtorch; the plug-in does.
for tool in eq-orbit eq-score eq-canon eq-uncanon eq-check eq-fit; do
  [ "$(ldd "$EQ_BIN/$tool" | grep -c -E 'libtorch|libc10' || true)" -eq 0 ] || fail "$tool links libtorch"
done
[ "$(ldd "$EQ_BIN/plugins/eq_torch.so" | grep -c libtorch_cpu)" -ge 1 ] || fail "eq_torch.so does not link libtorch"

"$python" - "$data/chelsea.png" "$tmp" <<'PY'
import sys, cv2, numpy as np
photo = cv2.imread(sys.argv[1])[60:113, 140:181]          # 41x53, BGR
cv2.imwrite(sys.argv[2] + "/photo.png", photo)
cv2.imwrite(sys.argv[2] + "/square.png", cv2.imread(sys.argv[1])[40:104, 150:214])  # 64x64
for k in range(4):
    cv2.imwrite(f"{sys.argv[2]}/turned{k}.png", np.ascontiguousarray(np.rot90(photo, k)))
side = 64
cv2.imwrite(sys.argv[2] + "/blank.png", np.zeros((side, side, 3), np.uint8))
y, x = np.mgrid[0:side, 0:side]
disk = (((x - (side - 1) / 2) ** 2 + (y - (side - 1) / 2) ** 2) <= 20 ** 2).astype(np.uint8) * 200
cv2.imwrite(sys.argv[2] + "/disk.png", np.dstack([disk, disk // 2, disk // 4]))
PY

# The shared objects a process opens, by the dynamic loader's own account.
opened() { LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -o 'file=[^ ]*' | sort -u; }
opened eq-canon -m "onnx:$onnx/c4_pooled.onnx" "$tmp/photo.png" >"$tmp/opened"
if grep -q -E 'libtorch|eq_torch' "$tmp/opened"; then
  fail "eq-canon with an ONNX model loads libtorch"
fi
opened eq-canon -m "torchscript:$ts/c4_sym.pt" "$tmp/photo.png" >"$tmp/opened"
grep -q 'libtorch_cpu' "$tmp/opened" || fail "eq-canon -m torchscript: does not load libtorch"

# The C4 and D4 networks: canonical images byte-invariant, g_est following the turn.
for k in 0 1 2 3; do
  eq-canon -m "torchscript:$ts/c4_sym.pt" -t "$tmp/t$k.json" "$tmp/turned$k.png" >"$tmp/c$k.png"
done
for k in 1 2 3; do
  cmp -s "$tmp/c0.png" "$tmp/c$k.png" || fail "c4_sym: canon(r^$k I) differs from canon(I)"
done
"$python" - "$tmp" "$ts/c4_sym.pt" <<'PY'
import json, sys
records = [json.load(open(f"{sys.argv[1]}/t{k}.json")) for k in range(4)]
assert records[0]["scorer"] == "torchscript:" + sys.argv[2], records[0]["scorer"]
g = [r["g_est"] for r in records]
assert all(g[k] == (g[0] + k) % 4 for k in range(4)), g
PY

# eq-check: the exact networks pass on C4 and D4, the reference CNN on C4 and, its orbit turned
# off the grid, on C8 with --disk-mask (no corners cut off) within 1e-2 (eq(7), "The probe":
# bilinear turns move its cosine scores by up to 0.0075 here).
check() {  # SUBCOMMAND GROUP MODEL [OPTIONS...]
  local sub=$1 group=$2 model=$3
  shift 3
  eq-check "$sub" -g "$group" -m "$model" "$@" "$tmp/photo.png" "$tmp/square.png" >"$tmp/check" ||
    fail "eq-check $sub -g $group -m $model $*: $(cat "$tmp/check")"
}
check scorer C4 "torchscript:$ts/c4_sym.pt" --tolerance 1e-4
check canon C4 "torchscript:$ts/c4_sym.pt"
check scorer D4 "torchscript:$ts/d4_sym.pt" --tolerance 1e-4
check canon D4 "torchscript:$ts/d4_sym.pt"
check scorer C4 "torchscript:$ts/reference_cnn.pt" --tolerance 1e-4
check canon C4 "torchscript:$ts/reference_cnn.pt"
check scorer C8 "torchscript:$ts/reference_cnn.pt" --disk-mask --tolerance 1e-2
# eq-check canon under C8 with the reference CNN (eq(7), "Interpolated orbits and scorers that
# are not equivariant"): on the example scenes its choices hold and the canonical images agree
# within a mean of 2 levels; on the photo crops its margins (0.0002 to 0.004) are below what the
# 45-degree resampling moves its scores by (0.009), its choices flip, and the audit says so.
eq-check canon -g C8 --disk-mask --tolerance 2 -m "torchscript:$ts/reference_cnn.pt" \
  "$src"/examples/scenes/scene-*.png >"$tmp/check" || fail "canon C8 on the scenes: $(cat "$tmp/check")"
set +e
eq-check canon -g C8 --disk-mask --tolerance 2 -m "torchscript:$ts/reference_cnn.pt" \
  "$tmp/photo.png" "$tmp/square.png" >"$tmp/check"
status=$?
set -e
[ "$status" -eq 1 ] || fail "canon C8 on the crops: exit $status, wanted 1: $(cat "$tmp/check")"
grep -q "consistency failures" "$tmp/check" || fail "canon C8 on the crops: $(cat "$tmp/check")"

# The probe refuses the broken networks: exit 2, one line, nothing on stdout.
refuse() {
  local want=$1
  shift
  set +e
  "$@" >"$tmp/out" 2>"$tmp/err"
  local status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$*: exit $status, wanted 2 ($(cat "$tmp/err"))"
  [ ! -s "$tmp/out" ] || fail "$*: wrote to stdout"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "$*: not one line on stderr: $(cat "$tmp/err")"
  grep -qF -- "$want" "$tmp/err" || fail "$*: stderr lacks '$want': $(cat "$tmp/err")"
}
refuse "eq-canon: the TorchScript model '$ts/c4_reversed.pt' is not equivariant on the probe image at 53x53" \
  eq-canon -m "torchscript:$ts/c4_reversed.pt" "$tmp/photo.png"
grep -qF "move the other way round" "$tmp/err" || fail "c4_reversed: no hint: $(cat "$tmp/err")"
refuse "is not square" eq-canon -m "torchscript:$ts/c4_sym.pt:$ts/c4_nonsquare.json" "$tmp/photo.png"
refuse "differ from the probe's permuted ones" eq-canon -m "onnx:$onnx/c4_pooled.onnx:$ts/c4_nonsquare.json" "$tmp/photo.png"
grep -qF "its input_size [48, 32] is not square" "$tmp/err" || fail "c4_pooled, non-square: no hint: $(cat "$tmp/err")"
refuse "eq-score: the ONNX model '$ts/c4_reducemean.onnx' is not equivariant on the probe image" \
  eq-score -m "onnx:$ts/c4_reducemean.onnx" "$tmp/photo.png"
grep -qF "mean over H and W" "$tmp/err" || fail "c4_reducemean: no hint: $(cat "$tmp/err")"
# eq-check scorer does not probe: finding a network that is not equivariant is the audit's job,
# so it answers exit 1 with its report where the other tools refuse (with --no-probe the same).
# OpenCV's ReduceMean gives NaN here, which the scores' own check refuses.
for flag in "" --no-probe; do
  set +e
  eq-check scorer $flag -m "torchscript:$ts/c4_reversed.pt" --tolerance 1e-4 "$tmp/photo.png" \
    >"$tmp/no" 2>"$tmp/err"
  status=$?
  set -e
  [ "$status" -eq 1 ] || fail "eq-check scorer $flag -m c4_reversed.pt: exit $status, wanted 1 ($(cat "$tmp/err"))"
  grep -q "^verdict: FAIL" "$tmp/no" || fail "eq-check scorer $flag -m c4_reversed.pt: no FAIL verdict"
  [ ! -s "$tmp/err" ] || fail "eq-check scorer $flag -m c4_reversed.pt: stderr: $(cat "$tmp/err")"
done
refuse "gave a score that is not a finite number" \
  eq-score --no-probe -m "onnx:$ts/c4_reducemean.onnx" "$tmp/photo.png"

# Ties: blank and centred-disk frames canonicalize consistently with every shipped model
# fixture (their float margins are below the scale-relative tolerance of eq(7)).
for model in "onnx:$onnx/c4_pooled.onnx" "onnx:$onnx/c4_fields.onnx" "onnx:$onnx/reference_cnn.onnx" \
  "onnx:$onnx/user_cnn.onnx" "torchscript:$ts/c4_sym.pt" "torchscript:$ts/reference_cnn.pt"; do
  for image in blank disk; do
    eq-check canon -g C4 -m "$model" "$tmp/$image.png" >"$tmp/tie" ||
      fail "eq-check canon -g C4 -m $model $image.png: $(cat "$tmp/tie")"
  done
done
for image in blank disk; do
  eq-check canon -g D4 -m "torchscript:$ts/d4_sym.pt" "$tmp/$image.png" >"$tmp/tie" ||
    fail "eq-check canon -g D4 -m d4_sym $image.png: $(cat "$tmp/tie")"
done
eq-score -m "torchscript:$ts/c4_sym.pt" "$tmp/blank.png" >"$tmp/blank.jsonl"
"$python" - "$tmp/blank.jsonl" <<'PY'
import json, sys
r = json.loads(open(sys.argv[1]).read())
assert r["ambiguous"] is True and r["element"] == 0, r
assert r["tie_tolerance"] > 1e-9, r  # the float floor, above the default
PY
# The built-in scorer keeps its exact tolerance.
eq-score "$tmp/blank.png" | "$python" -c 'import json, sys; assert json.load(sys.stdin)["tie_tolerance"] == 1e-9'

# -j 2: two workers, two copies of the network, the same records as -j 1.
cat "$tmp"/turned*.png "$tmp"/turned*.png >"$tmp/stream.png"
eq-canon -j 1 -m "torchscript:$ts/c4_sym.pt" -t "$tmp/j1.jsonl" "$tmp/stream.png" >"$tmp/j1.png"
eq-canon -j 2 -m "torchscript:$ts/c4_sym.pt" -t "$tmp/j2.jsonl" "$tmp/stream.png" >"$tmp/j2.png"
cmp -s "$tmp/j1.jsonl" "$tmp/j2.jsonl" || fail "-j 2 records differ from -j 1"
cmp -s "$tmp/j1.png" "$tmp/j2.png" || fail "-j 2 images differ from -j 1"

# Refusals of the command line and of bad files: one line each.
refuse "eq-score: cannot read the TorchScript model '$ts/c4_sym.pt': device 'cuda': this libtorch was built without CUDA" \
  eq-score --device cuda -m "torchscript:$ts/c4_sym.pt" "$tmp/photo.png"
refuse "unknown device 'gpu'" eq-score --device gpu -m "torchscript:$ts/c4_sym.pt" "$tmp/photo.png"
cp "$ts/c4_sym.json" "$tmp/m.json"
printf 'not a network' >"$tmp/m.pt"
refuse "eq-score: cannot read the TorchScript model '$tmp/m.pt': " \
  eq-score -m "torchscript:$tmp/m.pt" "$tmp/photo.png"
refuse "cannot read the TorchScript model '$tmp/none.pt'" \
  eq-canon -m "torchscript:$tmp/none.pt:$tmp/m.json" "$tmp/photo.png"
printf 'not a network' >"$tmp/m.onnx"
refuse "eq-score: cannot read the ONNX model '$tmp/m.onnx': " eq-score -m "onnx:$tmp/m.onnx:$tmp/m.json" "$tmp/photo.png"
# A truncated ONNX file: OpenCV's importer logs before it throws; only our line is left.
head -c 3000 "$onnx/c4_pooled.onnx" >"$tmp/cut.onnx"
refuse "eq-score: cannot read the ONNX model '$tmp/cut.onnx': " eq-score -m "onnx:$tmp/cut.onnx:$tmp/m.json" "$tmp/photo.png"
refuse "--device cuda: ONNX models run on the CPU only" \
  eq-score --device cuda -m "onnx:$onnx/c4_pooled.onnx" "$tmp/photo.png"
set +e
eq-score --intra-threads 0 -m "torchscript:$ts/c4_sym.pt" "$tmp/photo.png" >"$tmp/out" 2>"$tmp/err"
status=$?
set -e
[ "$status" -eq 2 ] && [ ! -s "$tmp/out" ] || fail "--intra-threads 0: exit $status"
head -n 1 "$tmp/err" | grep -qF "eq-score: --intra-threads must be between 1 and 1024, not 0" ||
  fail "--intra-threads 0: $(cat "$tmp/err")"
echo "ok"
