#!/usr/bin/env bash
# eq-fit's failures: status 2, one "eq-fit: " line naming the bad value (plus the "Try" line
# for usage errors), nothing on stdout, and no model file.
set -u
tool="$EQ_BIN/eq-fit"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
data=/usr/lib/python3/dist-packages/skimage/data
cp "$data/camera.png" "$tmp/camera.png"

# expect LINES WANT INPUT ARGS...: run with INPUT on stdin; LINES is 1, or 2 for a usage error.
expect() {
  local lines=$1 want=$2 input=$3
  shift 3
  rm -f "$tmp/m.json"
  if [ -n "$input" ]; then
    "$tool" "$@" <"$input" >"$tmp/out" 2>"$tmp/err"
  else
    "$tool" "$@" </dev/null >"$tmp/out" 2>"$tmp/err"
  fi
  local status=$? first
  first=$(head -n 1 "$tmp/err")
  local name="eq-fit $*"
  [ "$status" -eq 2 ] || { echo "FAIL $name: status $status, not 2"; fail=1; }
  [ ! -s "$tmp/out" ] || { echo "FAIL $name: stdout: $(head -c 200 "$tmp/out")"; fail=1; }
  [ ! -e "$tmp/m.json" ] || { echo "FAIL $name: a model file was written"; fail=1; }
  case "$first" in
    "eq-fit: "*"$want"*) ;;
    *) printf 'FAIL %s\n  want: eq-fit: ...%s...\n  got:  %s\n' "$name" "$want" "$first"; fail=1 ;;
  esac
  [ "$(wc -l <"$tmp/err")" -eq "$lines" ] || { echo "FAIL $name: stderr has $(wc -l <"$tmp/err") lines"; cat "$tmp/err"; fail=1; }
  if [ "$lines" -eq 2 ] && [ "$(tail -n 1 "$tmp/err")" != "Try 'eq-fit --help' for more information." ]; then
    echo "FAIL $name: no Try line"; fail=1
  fi
  if ls "$tmp"/.m.json.tmp.* >/dev/null 2>&1; then
    echo "FAIL $name: a temporary file was left"; fail=1
  fi
}

m=(--model "$tmp/m.json")
# Bad options: refused before anything is read.
expect 2 "the number of orientation bins must be a multiple of 8 in [8, 64], not 12" "" "${m[@]}" --orientations 12 "$tmp/camera.png"
expect 2 "the thumbnail size must be in [0, 64], not 65" "" "${m[@]}" --thumbnail 65 "$tmp/camera.png"
expect 2 "the thumbnail size and the orientation cells cannot both be 0" "" "${m[@]}" --thumbnail 0 --cells 0 "$tmp/camera.png"
expect 2 "the held-out fraction must be in [0, 1), not 1.000000" "" "${m[@]}" --held-out 1 "$tmp/camera.png"
expect 2 "the regularization must be a finite number > 0, not -1.000000" "" "${m[@]}" --regularization -1 "$tmp/camera.png"
expect 2 "the iterations must be at least 1, not 0" "" "${m[@]}" --iterations 0 "$tmp/camera.png"
expect 2 "--model is required" "" "$tmp/camera.png"
expect 2 "'C0'" "" "${m[@]}" -g C0 "$tmp/camera.png"
expect 2 "--root requires --records" "" "${m[@]}" --root "$tmp" "$tmp/camera.png"
expect 2 "excludes" "" "${m[@]}" --records "$tmp/r.jsonl" "$tmp/camera.png"
expect 2 "--max-pixels must be at least 1" "" "${m[@]}" --max-pixels 0 "$tmp/camera.png"

# Bad input.
expect 1 "cannot open '$tmp/none.png'" "" "${m[@]}" "$tmp/none.png"
expect 1 "standard input holds no image to fit on" "" "${m[@]}"
mkdir "$tmp/empty"
expect 1 "the folder '$tmp/empty' holds no image to fit on" "" "${m[@]}" "$tmp/empty"
mkdir "$tmp/mixed"
cp "$tmp/camera.png" "$tmp/mixed/a.png"
echo "not an image" >"$tmp/mixed/b.txt"
expect 1 "$tmp/mixed/b.txt" "" "${m[@]}" "$tmp/mixed"
printf '{"path": "camera.png"}\n' >"$tmp/r.jsonl"
expect 1 "'$tmp/r.jsonl' line 1 has no \"image\" path" "" "${m[@]}" --records "$tmp/r.jsonl"
printf '{"image": "camera.png"}\n{"image": "gone.png"}\n' >"$tmp/r.jsonl"
expect 1 "'$tmp/r.jsonl' line 2: cannot open '$tmp/gone.png'" "" "${m[@]}" --records "$tmp/r.jsonl"
printf '{"image": "camera.png"}\n' >"$tmp/r.jsonl"
expect 1 "line 1: cannot open '/nowhere/camera.png'" "" "${m[@]}" --records "$tmp/r.jsonl" --root /nowhere
printf '{"image": "camera.png"\n' >"$tmp/r.jsonl"
expect 1 "'$tmp/r.jsonl' line 1 is not valid JSON" "" "${m[@]}" --records "$tmp/r.jsonl"
head -c 3000 "$tmp/camera.png" >"$tmp/cut.png"
expect 1 "cut.png" "" "${m[@]}" "$tmp/cut.png"
expect 1 "no image to train on (1 read, 1 held out)" "" "${m[@]}" --held-out 0.999999 --seed 3 "$tmp/camera.png"
expect 1 "'/nonexistent/m.json'" "" --model /nonexistent/m.json --held-out 0 "$tmp/camera.png"

exit $fail
