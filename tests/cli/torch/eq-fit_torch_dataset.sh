#!/usr/bin/env bash
# eq-fit --network from datasets in their own formats: a G-CNN trained for 2 epochs from two HDF5
# files (48 x 48 and 40 x 40 frames: resized to the input size) and a reference CNN from RLDS
# shards are the same files, byte for byte, as the networks trained from the same frames
# exported as image files (fit_dataset_fixture.py, Python's), and eq-score loads them with
# -m torchscript:. Registered only when the TorchScript plug-in is built. About 10 s.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
. "$here/fit_dataset.inc"
net=(--epochs 2 --input-size 32 --width 2 --layers 2 --kernel 3 --batch 8)
train() {  # NAME MODEL ARGS...
  local name=$1 model=$2
  shift 2
  "$fit" --model "$model" "${net[@]}" "$@" >"$model.report" 2>"$tmp/err" ||
    { echo "FAIL $name: $(cat "$tmp/err")"; fail=1; }
}
same() {  # NAME A B
  cmp -s "$2" "$3" || { echo "FAIL $1: $(basename "$2") and $(basename "$3") differ"; fail=1; }
}

train "gcnn from hdf5" "$tmp/h.pt" --network gcnn --dataset hdf5 -i obs/agentview_rgb \
  "$d/train.hdf5" "$d/small.hdf5"
train "gcnn from the folder" "$tmp/f.pt" --network gcnn "$d/frames"
same "gcnn: hdf5 vs folder" "$tmp/h.pt" "$tmp/f.pt"
same "gcnn: hdf5 vs folder, pre-processing" "$tmp/h.json" "$tmp/f.json"
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); sys.exit(r["images"] != 34)' "$tmp/h.pt.report" ||
  { echo "FAIL the gcnn report: $(cat "$tmp/h.pt.report")"; fail=1; }

train "refcnn from rlds" "$tmp/r.pt" --network refcnn -g C8 --canvas diagonal --dataset rlds \
  -i steps/observation/image "$d"/rlds/x-train.tfrecord-*
train "refcnn from the folder" "$tmp/rf.pt" --network refcnn -g C8 --canvas diagonal "$d/rlds-frames"
same "refcnn: rlds vs folder" "$tmp/r.pt" "$tmp/rf.pt"

for m in "$tmp/h.pt" "$tmp/r.pt"; do
  g=C4 canvas=square
  [ "$m" = "$tmp/r.pt" ] && g=C8 canvas=diagonal
  cat "$d"/held/up_0.png "$d"/held/turn_0_1.png |
    "$EQ_BIN/eq-score" -g $g --canvas $canvas -m "torchscript:$m" >"$tmp/scores" 2>"$tmp/err" || { echo "FAIL eq-score -m torchscript:$(basename "$m"): $(cat "$tmp/err")"; fail=1; }
  [ "$(wc -l <"$tmp/scores")" -eq 2 ] || { echo "FAIL eq-score -m torchscript:$(basename "$m"): $(cat "$tmp/scores")"; fail=1; }
done
exit $fail
