#!/bin/bash
# ONNX scorers from the command line: eq-score and eq-canon with the fixtures of
# tests/fixtures/onnx (reference CNN, C4 group network, a network that is not equivariant),
# invariance of the canonical image under an equivariant network, eq-check catching the one
# that is not, the tools not linking opencv_dnn, and every refusal as one line on stderr with
# exit status 2 and nothing on stdout.
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
onnx=$src/tests/fixtures/onnx
data=/usr/lib/python3/dist-packages/skimage/data
python=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
[ -r "$data/chelsea.png" ] || { echo "SKIP: python3-skimage is not installed" >&2; exit 77; }

# The tools do not link opencv_dnn; the plug-in does, and only it.
for tool in eq-score eq-canon eq-check; do
  [ "$(ldd "$EQ_BIN/$tool" | grep -c dnn || true)" -eq 0 ] || fail "$tool links opencv_dnn"
done
[ "$(ldd "$EQ_BIN/plugins/eq_dnn.so" | grep -c libopencv_dnn)" -ge 1 ] || fail "eq_dnn.so does not link dnn"

# A small photo of odd size, and its three quarter turns as a PNG stream.
"$python" - "$data/chelsea.png" "$tmp" <<'PY'
import sys, cv2, numpy as np
photo = cv2.imread(sys.argv[1])[60:113, 140:181]          # 41x53, BGR
cv2.imwrite(sys.argv[2] + "/photo.png", photo)
for k in range(4):
    cv2.imwrite(f"{sys.argv[2]}/turned{k}.png", np.ascontiguousarray(np.rot90(photo, k)))
PY

# eq-score with a reference network: one record, four scores, the scorer named.
eq-score -m "onnx:$onnx/reference_cnn.onnx" "$tmp/photo.png" >"$tmp/ref.jsonl"
"$python" - "$tmp/ref.jsonl" "$onnx/reference_cnn.onnx" <<'PY'
import json, sys
(line,) = open(sys.argv[1]).read().splitlines()
r = json.loads(line)
assert r["scorer"] == "onnx:" + sys.argv[2], r["scorer"]
assert len(r["scores"]) == 4 and all(-1 <= s <= 1 for s in r["scores"]), r["scores"]
assert r["element"] == max(range(4), key=lambda i: r["scores"][i]), r
PY

# The C4 group network: the canonical image of every turn is the same, byte for byte, and
# g_est follows the turn (consistency), with the pooled and with the unpooled network.
for model in c4_pooled c4_fields; do
  for k in 0 1 2 3; do
    eq-canon -m "onnx:$onnx/$model.onnx" -t "$tmp/t$k.json" "$tmp/turned$k.png" >"$tmp/c$k.png"
  done
  for k in 1 2 3; do
    cmp -s "$tmp/c0.png" "$tmp/c$k.png" || fail "$model: canon(r^$k I) differs from canon(I)"
  done
  "$python" - "$tmp" <<'PY'
import json, sys
g = [json.load(open(f"{sys.argv[1]}/t{k}.json"))["g_est"] for k in range(4)]
assert all(g[k] == (g[0] + k) % 4 for k in range(4)), g
PY
done

# A frame stream: one record per frame; a pre-processing file named after a second colon.
cat "$tmp"/turned*.png | eq-score -m "onnx:$onnx/c4_pooled.onnx:$onnx/c4_pooled.json" >"$tmp/s.jsonl"
[ "$(wc -l <"$tmp/s.jsonl")" -eq 4 ] || fail "a stream of 4 frames did not give 4 records"

# eq-check: the equivariant network passes (within float round-off), the other is caught. The
# other tools' probe refuses it at once (exit 2); eq-check scorer runs no probe and answers with
# its report (exit 1), as eq-check canon does with --no-probe.
eq-check scorer -m "onnx:$onnx/c4_pooled.onnx" --tolerance 1e-4 "$tmp/photo.png" >"$tmp/ok" ||
  fail "eq-check scorer failed the equivariant network: $(cat "$tmp/ok")"
set +e
eq-score -m "onnx:$onnx/not_equivariant.onnx" "$tmp/photo.png" >"$tmp/probed" 2>"$tmp/probed.err"
probed_status=$?
eq-check scorer -m "onnx:$onnx/not_equivariant.onnx" --tolerance 1e-4 "$tmp/photo.png" >"$tmp/no"
status=$?
eq-check canon --no-probe -m "onnx:$onnx/not_equivariant.onnx" "$tmp/photo.png" >"$tmp/nocanon"
canon_status=$?
set -e
[ "$probed_status" -eq 2 ] && grep -q "is not equivariant on the probe image" "$tmp/probed.err" ||
  fail "eq-score: exit $probed_status for the non-equivariant network: $(cat "$tmp/probed.err")"
[ "$status" -eq 1 ] || fail "eq-check scorer: exit $status for the non-equivariant network"
grep -q "^verdict: FAIL" "$tmp/no" || fail "eq-check scorer: no FAIL verdict"
[ "$canon_status" -eq 1 ] || fail "eq-check canon: exit $canon_status for the non-equivariant network"

# The Fashion-MNIST CNN of examples/fashion-mnist (train_cnn.py): the first 250 test images,
# turned by every element of C4, canonicalized back to upright at least 95 % of the time
# (about 98 % on all 10,000; the README has the figure).
fashion=/usr/share/datasets/fashion-mnist/t10k-images-idx3-ubyte.gz
if [ -r "$fashion" ]; then
  "$python" - "$fashion" "$tmp/fashion.pgm" <<'PY'
import gzip, sys, numpy as np
images = np.frombuffer(gzip.open(sys.argv[1]).read()[16:], np.uint8).reshape(-1, 28, 28)[:250]
with open(sys.argv[2], "wb") as f:
    for k in range(4):
        for image in images:
            f.write(b"P5\n28 28\n255\n" + np.ascontiguousarray(np.rot90(image, k)).tobytes())
PY
  eq-score -m "onnx:$src/examples/fashion-mnist/cnn.onnx" "$tmp/fashion.pgm" >"$tmp/fashion.jsonl"
  "$python" - "$tmp/fashion.jsonl" <<'PY'
import json, sys
g = [json.loads(line)["g_est"] for line in open(sys.argv[1])]
assert len(g) == 1000, len(g)
rate = sum(g[i] == i // 250 for i in range(1000)) / 1000  # frame i is turned by i // 250
print(f"Fashion-MNIST CNN identity rate on 250 test images x C4: {rate:.3f}")
assert rate >= 0.95, rate
PY
else
  echo "note: $fashion is not installed (dataset-fashion-mnist); the CNN check is skipped"
fi

# Refusals: exit 2, one line on stderr naming the problem, nothing on stdout.
refuse() {
  local want=$1
  shift
  set +e
  "$@" >"$tmp/out" 2>"$tmp/err"
  local status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$*: exit $status, wanted 2"
  [ ! -s "$tmp/out" ] || fail "$*: wrote to stdout"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "$*: not one line on stderr: $(cat "$tmp/err")"
  grep -qF -- "$want" "$tmp/err" || fail "$*: stderr lacks '$want': $(cat "$tmp/err")"
}
cp "$onnx/c4_pooled.onnx" "$tmp/m.onnx"
refuse "cannot open the pre-processing file '$tmp/m.json'" \
  eq-score -m "onnx:$tmp/m.onnx" "$tmp/photo.png"
echo '{"kind": "group", "group": "C4", "channels": "rgb", "pol": "max"}' >"$tmp/m.json"
refuse "eq-score: the pre-processing file '$tmp/m.json' has an unknown key 'pol' (did you mean 'pool'?)" \
  eq-score -m "onnx:$tmp/m.onnx" "$tmp/photo.png"
echo '{"kind": "group", "group": "C4", "channels": "rgb"}' >"$tmp/m.json"
refuse "eq-canon: the ONNX model '$tmp/m.onnx' was made for C4" \
  eq-canon -g D4 -m "onnx:$tmp/m.onnx" "$tmp/photo.png"
echo '{"kind": "group", "group": "C8", "channels": "rgb"}' >"$tmp/m.json"
refuse "gave an output of shape [1, 4] for one image of C8; expected [1, 8 * F]" \
  eq-canon -g C8 -m "onnx:$tmp/m.onnx" "$tmp/photo.png"
echo '{"kind": "scalar", "channels": "rgb"}' >"$tmp/m.json"
refuse "gave an output of shape [4, 4] for a batch of 4 images; expected [4] or [4, 1]" \
  eq-score -m "onnx:$tmp/m.onnx" "$tmp/photo.png"
printf 'not a network' >"$tmp/m.onnx"
refuse "eq-score: cannot read the ONNX model '$tmp/m.onnx': " \
  eq-score -m "onnx:$tmp/m.onnx" "$tmp/photo.png"
refuse "cannot read the ONNX model '$tmp/none.onnx'" \
  eq-canon -m "onnx:$tmp/none.onnx:$tmp/m.json" "$tmp/photo.png"
echo "ok"
