#!/usr/bin/env bash
# eq-fit --dataset hdf5|rlds: the images of HDF5 demonstrations and RLDS shards feed eq-fit as
# they are. The datasets and the same frames exported as image files are Python's
# (fit_dataset_fixture.py: h5py, python3-protobuf, PIL, from the skimage photographs), so the
# model from the dataset must be byte for byte the model from the exported folder and frame
# stream, with mixed sizes across files and --every; the model then turns held-out turned
# copies back upright in eq-canon; bad datasets are one line, exit 2, nothing on stdout and no
# model file. About 3 s.
set -u
here=$(cd "$(dirname "$0")" && pwd)
. "$here/fit_dataset.inc"
same() {  # NAME A B: two model files, byte for byte
  cmp -s "$2" "$3" || { echo "FAIL $1: $(basename "$2") and $(basename "$3") differ"; fail=1; }
}
run() {  # NAME ARGS...: must succeed with an empty stderr
  local name=$1
  shift
  "$fit" "$@" >"$tmp/out" 2>"$tmp/err" && [ ! -s "$tmp/err" ] ||
    { echo "FAIL $name: $(cat "$tmp/err")"; fail=1; }
}

# HDF5: two files, 48 x 48 and 40 x 40 frames, against the exported folder and frame stream.
run "hdf5" --model "$tmp/hdf5.json" --dataset hdf5 -i obs/agentview_rgb "$d/train.hdf5" "$d/small.hdf5"
cp "$tmp/out" "$tmp/hdf5.report"
run "folder" --model "$tmp/folder.json" "$d/frames"
cat "$d"/frames/*.png | "$fit" --model "$tmp/stream.json" >/dev/null 2>&1 || { echo "FAIL stream"; fail=1; }
same "hdf5 vs folder" "$tmp/hdf5.json" "$tmp/folder.json"
same "hdf5 vs stream" "$tmp/hdf5.json" "$tmp/stream.json"
"$py" -c 'import json,sys; r=json.load(open(sys.argv[1])); sys.exit(r["images"] != 34)' "$tmp/hdf5.report" ||
  { echo "FAIL the report does not count 34 images: $(cat "$tmp/hdf5.report")"; fail=1; }
# --every 2: steps 0, 2, 4 of each demo; -g D4 and a second key through the same path.
run "hdf5 --every 2" --model "$tmp/every.json" -g D4 --dataset hdf5 -i obs/agentview_rgb --every 2 "$d/train.hdf5"
run "even folder" --model "$tmp/even.json" -g D4 "$d/even"
same "--every 2 vs its folder" "$tmp/every.json" "$tmp/even.json"
run "hdf5 wrist" --model "$tmp/wrist.json" --dataset hdf5 -i obs/eye_in_hand_rgb "$d/train.hdf5"
cmp -s "$tmp/wrist.json" "$tmp/every.json" && { echo "FAIL the wrist key gave the agentview model"; fail=1; }

# libhdf5 and protobuf are the plug-in's: eq-fit links neither, and loads them only to read a
# dataset (the dynamic loader's own account).
ldd "$fit" | grep -E -q 'libhdf5|libprotobuf' && { echo "FAIL eq-fit links libhdf5 or libprotobuf"; fail=1; }
opened() { LD_DEBUG=files "$@" 2>&1 >/dev/null | grep -o 'file=[^ ]*' | sort -u; }
opened "$fit" --model "$tmp/lazy.json" "$d/frames" | grep -E -q 'eq_datasets|libhdf5|libprotobuf' &&
  { echo "FAIL eq-fit on a folder loads the dataset plug-in"; fail=1; }
opened "$fit" --model "$tmp/lazy.json" --dataset hdf5 -i obs/agentview_rgb "$d/small.hdf5" |
  grep -q 'eq_datasets.so' || { echo "FAIL eq-fit --dataset does not load eq_datasets.so"; fail=1; }

# RLDS: two shards (PNG, JPEG) against their images as files.
run "rlds" --model "$tmp/rlds.json" --dataset rlds -i steps/observation/image "$d"/rlds/x-train.tfrecord-*
run "rlds folder" --model "$tmp/rlds-folder.json" "$d/rlds-frames"
same "rlds vs folder" "$tmp/rlds.json" "$tmp/rlds-folder.json"

# The model works: trained on all the demos (nothing held out), eq-canon brings every turned
# copy of crops it never saw (the camera between two recorded steps) back to the upright crop,
# pixel for pixel.
run "hdf5 all" --model "$tmp/all.json" --held-out 0 --dataset hdf5 -i obs/agentview_rgb "$d/train.hdf5"
for turned in "$d"/held/turn_*.png; do
  "$EQ_BIN/eq-canon" -m "fitted:$tmp/all.json" -o png "$turned" >"$tmp/canon_${turned##*/}" 2>"$tmp/err" ||
    { echo "FAIL eq-canon: $(cat "$tmp/err")"; fail=1; }
done
"$py" - "$d/held" "$tmp" <<'PY' || fail=1
import glob, os, sys
import numpy as np
from PIL import Image
held, tmp = sys.argv[1:]
wrong = []
for turned in sorted(glob.glob(f"{held}/turn_*.png")):
    k = os.path.basename(turned).split("_")[1]
    up = np.asarray(Image.open(f"{held}/up_{k}.png"))
    canon = np.asarray(Image.open(f"{tmp}/canon_{os.path.basename(turned)}"))
    if canon.shape != up.shape or (canon != up).any():
        wrong.append(os.path.basename(turned))
if len(glob.glob(f"{held}/turn_*.png")) != 32 or wrong:
    print(f"FAIL eq-canon -m fitted did not bring back upright: {wrong}")
    sys.exit(1)
PY

# Bad datasets: one line, exit 2, nothing on stdout, no model file.
bad() {  # NAME LINES TEXT ARGS...
  local name=$1 lines=$2 text=$3
  shift 3
  rm -f "$tmp/m.json"
  "$fit" --model "$tmp/m.json" "$@" >"$tmp/out" 2>"$tmp/err"
  local status=$?
  [ "$status" -eq 2 ] || { echo "FAIL $name: status $status"; fail=1; }
  [ ! -s "$tmp/out" ] || { echo "FAIL $name: stdout: $(head -c 200 "$tmp/out")"; fail=1; }
  [ ! -e "$tmp/m.json" ] || { echo "FAIL $name: a model file was written"; fail=1; }
  [ "$(wc -l <"$tmp/err")" -eq "$lines" ] || { echo "FAIL $name: $(cat "$tmp/err")"; fail=1; }
  case "$(head -n 1 "$tmp/err")" in
    "eq-fit: "*"$text"*) ;;
    *) printf 'FAIL %s\n  want: eq-fit: ...%s...\n  got:  %s\n' "$name" "$text" "$(head -n 1 "$tmp/err")"; fail=1 ;;
  esac
}
h=(--dataset hdf5 -i obs/agentview_rgb)
r=(--dataset rlds -i steps/observation/image)
bad "missing key" 1 "'$d/train.hdf5' data/demo_0 has no dataset 'obs/depth'; its image datasets: 'obs/agentview_rgb', 'obs/eye_in_hand_rgb'" \
  --dataset hdf5 -i obs/depth "$d/train.hdf5"
bad "not uint8 images" 1 "'$d/bad/float.hdf5' data/demo_0/obs/agentview_rgb is 6 x 48 x 48 x 3 of other than 8-bit samples: expected T x H x W x C uint8 images" \
  "${h[@]}" "$d/bad/float.hdf5"
bad "not images at all" 1 "data/demo_0/obs/ee_pos is 6 x 3 of other than 8-bit samples: expected T x H x W x C uint8 images" \
  --dataset hdf5 -i obs/ee_pos "$d/train.hdf5"
bad "no images" 1 "'$d/bad/empty.hdf5' holds no image 'obs/agentview_rgb' to fit on" "${h[@]}" "$d/bad/empty.hdf5"
bad "huge image" 1 "'$d/bad/huge.hdf5' data/demo_0 step 0 announces 100000x100000 pixels (10000000000), more than the limit of" \
  "${h[@]}" "$d/bad/huge.hdf5"
bad "--max-pixels" 1 "'$d/train.hdf5' data/demo_0 step 0 announces 48x48 pixels (2304), more than the limit of 2000 pixels" \
  "${h[@]}" --max-pixels 2000 "$d/train.hdf5"
bad "--max-pixels (rlds)" 1 "record 0 step 0 'steps/observation/image' announces 48x48 pixels (2304), more than the limit of 2000 pixels" \
  "${r[@]}" --max-pixels 2000 "$d/rlds/x-train.tfrecord-00000-of-00002"
bad "cut file" 1 "cannot open '$d/bad/cut.hdf5' as an HDF5 file (cut short or not HDF5)" "${h[@]}" "$d/train.hdf5" "$d/bad/cut.hdf5"
bad "not HDF5" 1 "cannot open '$d/frames/0000.png' as an HDF5 file" "${h[@]}" "$d/frames/0000.png"
bad "missing file" 1 "cannot open '$d/none.hdf5' as an HDF5 file" "${h[@]}" "$d/none.hdf5"
bad "corrupt shard" 1 "'$d/bad/crc-train.tfrecord' record " "${r[@]}" "$d/bad/crc-train.tfrecord"
grep -q "has a bad data CRC (the file is corrupted)" "$tmp/err" || { echo "FAIL corrupt shard: $(cat "$tmp/err")"; fail=1; }
bad "missing feature" 1 "record 0 has no feature 'steps/image'; its bytes features: 'steps/language_instruction', 'steps/observation/image'" \
  --dataset rlds -i steps/image "$d/rlds/x-train.tfrecord-00000-of-00002"
bad "float feature" 1 "record 0 feature 'steps/action' is not a bytes list of encoded images" \
  --dataset rlds -i steps/action "$d/rlds/x-train.tfrecord-00000-of-00002"
bad "not images (rlds)" 1 "record 0 step 0 'steps/language_instruction' is not an image eq-tools can read" \
  --dataset rlds -i steps/language_instruction "$d/rlds/x-train.tfrecord-00000-of-00002"
bad "empty shard" 1 "'$d/bad/empty-train.tfrecord' holds no image 'steps/observation/image' to fit on" \
  "${r[@]}" "$d/bad/empty-train.tfrecord"
bad "two empty files" 1 "the 2 rlds files hold no image" "${r[@]}" "$d/bad/empty-train.tfrecord" "$d/bad/empty-train.tfrecord"
# Usage: refused before anything is read (two lines: the message and "Try ...").
bad "no key" 2 "--dataset hdf5 needs -i KEY: the image dataset of each demo" --dataset hdf5 "$d/train.hdf5"
bad "no files" 2 "--dataset rlds needs its SHARDs" "${r[@]}"
bad "key without dataset" 2 "-i KEY names the images of a dataset" -i obs/agentview_rgb "$d/frames"
bad "every without dataset" 2 "--every N takes steps of a dataset" --every 2 "$d/frames"
bad "every 0" 2 "--every must be at least 1, not 0" "${h[@]}" --every 0 "$d/train.hdf5"
bad "two folders" 2 "give one folder or frame stream as INPUT, not 2" "$d/frames" "$d/even"
bad "unknown format" 2 "--dataset: video not in {hdf5,rlds}" --dataset video -i x "$d/train.hdf5"

exit $fail
