#!/bin/bash
# eq-fit --network from the command line (eq-fit(1)), on crops of the sample photographs, in
# seconds: a G-CNN for C4 and D4 and the reference CNN for C8, trained on 16 images (a few
# epochs; what is tested is the plumbing and the geometry, not how well they learned); the model
# loads in every tool and in Python's torch.jit.load, which computes the activations eq-score
# turned into scores; eq-check canon passes C4 and D4 byte for byte; the report's identity rate
# is what eq-score chooses; the same seed gives the same files; the linear eq-fit does not load
# libtorch; the bad inputs (too few images, a loss that is not finite, an interrupt, options of
# the other model) are one line, exit 2 and no file. Then the messages of item 5 of issue 27:
# a state_dict, an ONNX file or a missing file given as TorchScript, an error inside the
# module, a dict output, "output": 1, a model saved in training mode, the probe on a non-square
# canvas, and a C8 network whose channels are j -> 5j.
# Registered only when the TorchScript plug-in is built (tests/CMakeLists.txt). Takes about 30 s.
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
cd "$tmp"

"$python" - "$data" <<'PY'
import os, sys, cv2
os.makedirs("up", exist_ok=True)
for k in range(16):
    photo = cv2.imread(os.path.join(sys.argv[1], ("astronaut.png", "chelsea.png")[k % 2]))
    y, x = (31 * k) % (photo.shape[0] - 32), (47 * k) % (photo.shape[1] - 32)
    cv2.imwrite("up/%02d.png" % k, photo[y:y + 32, x:x + 32])
cv2.imwrite("wide.png", cv2.imread(os.path.join(sys.argv[1], "chelsea.png"))[100:140, 100:180])
PY

# Runs a command that must fail: exit 2, nothing on stdout, LINES lines on stderr, the first
# holding WANT. refuse: one line; refuse_usage: a usage error, then "Try 'eq-fit --help' ...".
failing() {
  local lines=$1 want=$2
  shift 2
  set +e
  "$@" >out 2>err
  local status=$?
  set -e
  [ "$status" -eq 2 ] || fail "$*: exit $status, wanted 2 ($(cat err))"
  [ ! -s out ] || fail "$*: wrote to stdout"
  [ "$(wc -l <err)" -eq "$lines" ] || fail "$*: not $lines line(s) on stderr: $(cat err)"
  head -n 1 err | grep -qF -- "$want" || fail "$*: stderr lacks '$want': $(cat err)"
}
refuse() { failing 1 "$@"; }
refuse_usage() {
  failing 2 "$@"
  tail -n 1 err | grep -qF "Try 'eq-fit --help'" || fail "$*: $(cat err)"
}
net="--input-size 32 --width 2 --layers 2 --kernel 3 --batch 8"
small="--epochs 4 $net"

# A G-CNN for C4: the report, the files, eq-score, eq-check canon byte for byte.
# shellcheck disable=SC2086
eq-fit --network gcnn $small --held-out 0 --model c4.pt up >report.json
"$python" - <<'PY'
import json
r = json.load(open("report.json"))
assert r["network"] == "gcnn" and r["group"] == "C4" and r["model"] == "c4.pt", r
assert r["images"] == 16 and r["train_images"] == 16 and r["held_out_identity_rate"] is None, r
assert r["epochs"] == 4 and r["parameters"] > 0 and r["input_size"] == 32, r
pre = json.load(open("c4.json"))
assert pre["kind"] == "group" and pre["group"] == "C4" and pre["input_size"] == [32, 32], pre
assert pre["channels"] == "rgb" and len(pre["mean"]) == 3, pre
PY
cat up/*.png | eq-score -m torchscript:c4.pt >scores.jsonl
eq-check canon -m torchscript:c4.pt up/0[0-5].png wide.png >check || fail "canon C4: $(cat check)"
grep -q "verdict: pass" check || fail "canon C4: $(cat check)"

# The report's identity rate is eq-score's: images whose element 0 scores strictly highest.
"$python" - <<'PY'
import json
r = json.load(open("report.json"))
hits = 0
for line in open("scores.jsonl"):
    s = json.loads(line)["scores"]
    hits += all(s[0] > x for x in s[1:])
assert hits == round(16 * r["train_identity_rate"]), (hits, r["train_identity_rate"])
PY

# Python's torch.jit.load reads the model and computes the activations eq-score turned into
# scores (s_i = a_{-i mod 4}), from the pre-processing file's recipe.
"$python" - <<'PY'
import json, cv2, numpy as np, torch
pre = json.load(open("c4.json"))
net = torch.jit.load("c4.pt")
assert not net.training
for line, k in zip(open("scores.jsonl"), range(16)):
    bgr = cv2.imread("up/%02d.png" % k)
    x = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB).astype(np.float32) / 255.0
    x = (x - np.array(pre["mean"], np.float32)) / np.array(pre["std"], np.float32)
    with torch.no_grad():
        a = net(torch.from_numpy(x.transpose(2, 0, 1)[None].copy())).numpy()[0]
    s = json.loads(line)["scores"]
    for i in range(4):
        assert abs(s[i] - a[(-i) % 4]) <= 1e-4 * max(1.0, abs(a).max()), (k, i, s, a)
PY

# The same seed gives the same bytes; D4, byte for byte under its mirrors too.
# shellcheck disable=SC2086
eq-fit --network gcnn $small --held-out 0 --model again.pt up >/dev/null
cmp -s c4.pt again.pt || fail "the same seed gave another model"
cmp -s c4.json again.json || fail "the same seed gave another pre-processing file"
# shellcheck disable=SC2086
eq-fit --network gcnn -g D4 $small --model d4.pt up >/dev/null
eq-check canon -g D4 -m torchscript:d4.pt up/0[0-3].png wide.png >check || fail "canon D4: $(cat check)"

# The reference CNN for C8 with the disk mask: kind reference, the learned vector beside it.
# shellcheck disable=SC2086
eq-fit --network refcnn -g C8 --disk-mask $small --features 8 --model ref.pt up >/dev/null
"$python" -c 'import json; p = json.load(open("ref.json")); assert p["kind"] == "reference" and len(p["reference"]) == 8, p'
eq-canon -g C8 --disk-mask -m torchscript:ref.pt up/00.png >/dev/null

# The linear eq-fit does not load libtorch; a network does, through the plug-in.
LD_DEBUG=files eq-fit --held-out 0 --model linear.json up 2>opened >/dev/null
grep -q 'file=.*eq_fit\|file=' opened || fail "LD_DEBUG=files shows nothing"
grep -q -E 'file=[^ ]*(libtorch|eq_torch)' opened && fail "the linear eq-fit loads libtorch"
LD_DEBUG=files eq-fit --network gcnn --epochs 0 --input-size 8 --model lib.pt up 2>opened >/dev/null
grep -q 'file=[^ ]*libtorch_cpu' opened || fail "eq-fit --network does not load libtorch"

# Bad input: one line, exit 2, no file.
"$python" -c '
import cv2
for k in range(3): cv2.imwrite("few%d.png" % k, cv2.imread("up/%02d.png" % k))'
mkdir few && mv few?.png few/
refuse "eq-fit: 3 training images (3 read, 0 held out) are too few to train a network for C4: it needs at least 4" \
  eq-fit --network gcnn --held-out 0 --model few.pt few
[ ! -e few.pt ] && [ ! -e few.json ] || fail "too few images: a file was written"
refuse "the training loss is not a finite number (" \
  eq-fit --network gcnn $net --epochs 50 --learning-rate 1e30 --model nan.pt up
grep -qF " in epoch " err && grep -qF "; no model written" err || fail "non-finite loss: $(cat err)"
[ ! -e nan.pt ] && [ ! -e nan.json ] || fail "non-finite loss: a file was written"
refuse_usage "is an option of the linear model" eq-fit --network gcnn --thumbnail 8 --model x.pt up
refuse_usage "is an option of the networks: give --network gcnn or refcnn too" eq-fit --epochs 3 --model x.json up
refuse_usage "a network's model is a TorchScript file" eq-fit --network gcnn --model x.json up
refuse_usage "--network must be gcnn or refcnn, not 'gcn' (did you mean 'gcnn'?)" eq-fit --network gcn --model x.pt up
# An interrupt: no model, exit 2, one line; with --checkpoint the last whole epoch stays.
for checkpoint in "" --checkpoint; do
  rm -f int.pt int.json
  set +e
  eq-fit --network gcnn $net --epochs 100000 $checkpoint --model int.pt up >out 2>err &
  pid=$!
  sleep 3
  kill -INT "$pid"
  wait "$pid"
  status=$?
  set -e
  [ "$status" -eq 2 ] && [ ! -s out ] && [ "$(wc -l <err)" -eq 1 ] || fail "interrupt: exit $status: $(cat err)"
  grep -qF "eq-fit: interrupted (SIGINT) in epoch " err || fail "interrupt: $(cat err)"
  if [ -z "$checkpoint" ]; then
    [ ! -e int.pt ] && [ ! -e int.json ] || fail "interrupt: a file was written"
  else
    grep -qF "'int.pt' holds the checkpoint of epoch " err || fail "interrupt, checkpoint: $(cat err)"
    eq-score -m torchscript:int.pt up/00.png >/dev/null
  fi
  ls -a | grep -q '\.tmp\.' && fail "interrupt: a temporary file was left"
done

# Item 5: what the files are, in one line. (torch.jit.script reads the classes' source: a file.)
cat >models.py <<'PY'
import json, shutil, sys, torch
conv = torch.nn.Conv2d(3, 4, 3)
torch.save(conv.state_dict(), "state.pt")
torch.save(conv.state_dict(), "legacy.pt", _use_new_zipfile_serialization=False)
class Dict(torch.nn.Module):
    def forward(self, x):
        return {"logits": x.mean([2, 3]), "features": x.mean([1, 2, 3])}
class Pair(torch.nn.Module):
    def forward(self, x):
        a = x.mean([2, 3])
        return a * 0, a.mean(1, keepdim=True).repeat(1, 4)  # output 1: 4 equal activations
torch.jit.save(torch.jit.script(Dict().eval()), "dict.pt")
torch.jit.save(torch.jit.script(Pair().eval()), "pair.pt")
train = torch.jit.script(torch.nn.Sequential(torch.nn.Conv2d(3, 4, 1), torch.nn.AdaptiveAvgPool2d(1), torch.nn.Flatten()))
train.train()
torch.jit.save(train, "training.pt")
for name in ("state", "legacy", "dict"):
    shutil.copy(sys.argv[1] + "/c4_sym.json", name + ".json")
json.dump({"kind": "group", "group": "C4", "channels": "rgb", "output": 1}, open("pair.json", "w"))
json.dump({"kind": "reference", "channels": "rgb", "reference": [1, 0, 0, 0]}, open("training.json", "w"))
json.dump({"kind": "group", "group": "C4", "channels": "grey"}, open("grey.json", "w"))
PY
"$python" models.py "$ts"
refuse "cannot read the TorchScript model 'state.pt': a torch.save() archive (a state_dict or a pickled module), not a TorchScript module" \
  eq-score -m torchscript:state.pt up/00.png
refuse "cannot read the TorchScript model 'legacy.pt': a torch.save() file of the legacy format" \
  eq-score -m torchscript:legacy.pt up/00.png
cp "$onnx/c4_pooled.onnx" onnx.pt && cp "$onnx/c4_pooled.json" onnx.json
refuse "cannot read the TorchScript model 'onnx.pt': an ONNX model, not TorchScript: use -m onnx:onnx.pt" \
  eq-score -m torchscript:onnx.pt up/00.png
refuse "cannot read the TorchScript model 'none.pt': no such file" eq-score -m torchscript:none.pt:grey.json up/00.png
refuse "the model returned a dict (keys 'logits', 'features'); name the one to read with \"output\"" \
  eq-score --no-probe -m torchscript:dict.pt up/00.png
eq-score -m torchscript:pair.pt up/00.png >/dev/null  # "output": 1, a number
refuse "the module's code failed: Given groups=1, weight of size [8, 3, 3, 3], expected input[4, 1, 32, 32] to have 3 channels, but got 1 channels instead (at \"code/__torch__/" \
  eq-score -m "torchscript:$ts/c4_sym.pt:grey.json" up/00.png
grep -q "Traceback\|File \"<" err && fail "an error inside the module: the traceback was kept: $(cat err)"
grep -qF "(the pre-processing file 'grey.json' feeds 1 channel: \"channels\": \"grey\")" err ||
  fail "an error inside the module: no hint: $(cat err)"
cat up/00.png up/01.png | eq-score -m torchscript:training.pt 2>err >/dev/null
[ "$(grep -c "was saved in training mode; it is run in eval mode" err)" -eq 1 ] ||
  fail "training mode: not said once: $(cat err)"

# The probe on a non-square canvas (--canvas keep): the first frame is wide, the reversed
# network is refused all the same, at a square probe.
cat wide.png up/00.png >keep.png
refuse "eq-score: the TorchScript model '$ts/c4_reversed.pt' is not equivariant on the probe image at 80x80 (the larger side of the frames' 80x40 canvas)" \
  eq-score --canvas keep -m "torchscript:$ts/c4_reversed.pt" keep.png

# C8: a network whose channels are j -> 5j passes the quarter turns but not the probe off the
# grid; the network eq-fit trained passes.
# shellcheck disable=SC2086
eq-fit --network gcnn -g C8 --disk-mask $small --model c8.pt up >/dev/null
eq-score -g C8 --disk-mask -m torchscript:c8.pt up/00.png >/dev/null
cat >permute.py <<'PY'
import shutil, torch
class Permuted(torch.nn.Module):
    def __init__(self, inner):
        super().__init__()
        self.inner = inner
        self.register_buffer("order", torch.tensor([(5 * j) % 8 for j in range(8)]))
    def forward(self, x):
        return self.inner(x).index_select(1, self.order)
torch.jit.save(torch.jit.script(Permuted(torch.jit.load("c8.pt")).eval()), "c8_5j.pt")
shutil.copy("c8.json", "c8_5j.json")
PY
"$python" permute.py
refuse "is not equivariant on the directional probe image at 32x32 (cut to its disk): its activations of the probe turned by element 1 (45 deg) move as element 5's would" \
  eq-score -g C8 --disk-mask -m torchscript:c8_5j.pt up/00.png
grep -qF "channels numbered j -> 5 j mod 8" err || fail "j -> 5j: no hint: $(cat err)"
echo ok
