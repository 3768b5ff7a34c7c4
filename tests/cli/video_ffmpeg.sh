#!/usr/bin/env bash
# Videos through ffmpeg (eq-canon(1), VIDEOS): an mp4 decoded to a PAM stream, canonicalized
# with one transform record per frame, encoded back to an mp4. Lossless codecs (libx264rgb
# -qp 0, ffv1) so that pixels can be compared; the oracles are numpy's np.rot90 and ffmpeg's
# own transpose filter and ffprobe's timestamps, not eq-tools'.
set -u
canon="$EQ_BIN/eq-canon"
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null || {
  echo "ffmpeg is not installed (scripts/setup-deps --test)" >&2; exit 77; }
"$py" -c 'import numpy' 2>/dev/null || { echo "python3-numpy is not installed" >&2; exit 77; }

check() {  # NAME EXPECTED GOT
  if [ "$2" != "$3" ]; then
    printf 'FAIL %s\n  expected: %s\n  got:      %s\n' "$1" "$2" "$3"
    fail=1
  fi
}
ff() { ffmpeg -hide_banner -loglevel error -nostdin -y "$@"; }
decode() {  # VIDEO: its frames as a PAM stream on stdout, one per coded frame
  ff -i "$1" -fps_mode passthrough -f image2pipe -c:v pam -pix_fmt rgb24 -
}
pts() { ffprobe -v error -select_streams v -show_entries frame=pts_time -of csv=p=0 "$1"; }
frames() { grep -ac '^ENDHDR$' "$1"; }

# A 12-frame 48x48 clip at 12 fps whose content is not symmetric (testsrc's counter and bars),
# so that the canonical element varies with the content; and the same clip turned a quarter
# turn counter-clockwise by ffmpeg (transpose=cclock); and a second camera, its negative.
ff -f lavfi -i testsrc=size=48x48:rate=12:duration=1 \
  -filter_complex '[0]split=3[a][b][c];[b]transpose=cclock[t];[c]negate[n]' \
  -map '[a]' -c:v libx264rgb -qp 0 "$tmp/in.mp4" -map '[t]' -c:v libx264rgb -qp 0 "$tmp/turned.mp4" \
  -map '[n]' -c:v libx264rgb -qp 0 "$tmp/wrist.mp4"

# The recipe of eq-canon(1): decode, canonicalize, encode at the input's frame rate.
rate=$(ffprobe -v error -select_streams v -show_entries stream=r_frame_rate -of csv=p=0 "$tmp/in.mp4")
check "frame rate" "12/1" "$rate"
decode "$tmp/in.mp4" >"$tmp/in.pam"
"$canon" -g C4 -o pam -t "$tmp/rec.jsonl" "$tmp/in.pam" >"$tmp/canon.pam"
check "eq-canon status" 0 $?
ff -f pam_pipe -framerate "$rate" -i "$tmp/canon.pam" -c:v libx264rgb -qp 0 "$tmp/out.mp4"
check "frames in" 12 "$(frames "$tmp/in.pam")"
check "records" 12 "$(wc -l <"$tmp/rec.jsonl")"
check "canonical frames" 12 "$(frames "$tmp/canon.pam")"
check "timestamps kept" "$(pts "$tmp/in.mp4")" "$(pts "$tmp/out.mp4")"
# Lossless both ways: the mp4 written holds the canonical frames byte for byte.
decode "$tmp/out.mp4" | cmp -s - "$tmp/canon.pam" || { echo "FAIL out.mp4 is not canon.pam"; fail=1; }

# Each canonical frame is np.rot90 of its input frame by the record's element, and the records
# say what a 48x48 C4 record must.
"$py" - "$tmp/in.pam" "$tmp/canon.pam" "$tmp/rec.jsonl" <<'EOF' || fail=1
import json, sys
import numpy as np

def pam_frames(path):
    data = open(path, "rb").read()
    frames, pos = [], 0
    while pos < len(data):
        end = data.index(b"ENDHDR\n", pos) + 7
        head = dict(l.split(b" ", 1) for l in data[pos:end].split(b"\n")[1:-2])
        w, h, d = int(head[b"WIDTH"]), int(head[b"HEIGHT"]), int(head[b"DEPTH"])
        frames.append(np.frombuffer(data, np.uint8, w * h * d, end).reshape(h, w, d))
        pos = end + w * h * d
    return frames

ins, outs = pam_frames(sys.argv[1]), pam_frames(sys.argv[2])
recs = [json.loads(l) for l in open(sys.argv[3])]
bad = 0
elements = set()
for n, (a, b, r) in enumerate(zip(ins, outs, recs)):
    k = r["element"]
    elements.add(k)
    if r["input_size"] != [48, 48] or r["group"] != "C4" or not r["exact"]:
        print(f"FAIL frame {n}: record {r}"); bad = 1
    if not np.array_equal(np.rot90(a, k), b):
        print(f"FAIL frame {n}: not np.rot90(frame, {k})"); bad = 1
if len(ins) != 12 or len(outs) != 12 or len(recs) != 12:
    print("FAIL frame counts", len(ins), len(outs), len(recs)); bad = 1
sys.exit(bad)
EOF

# Invariance: the turned clip has the same canonical frames, byte for byte.
decode "$tmp/turned.mp4" | "$canon" -g C4 -o pam -t "$tmp/turned.jsonl" >"$tmp/turned-canon.pam"
cmp -s "$tmp/turned-canon.pam" "$tmp/canon.pam" || { echo "FAIL turned clip: other canonical frames"; fail=1; }

# A second camera turned by the first camera's records (eq-canon --apply), frame n by record n.
decode "$tmp/wrist.mp4" | "$canon" --apply "$tmp/rec.jsonl" -o pam >"$tmp/wrist-canon.pam"
check "--apply status" 0 $?
# negate commutes with turning: the second camera's canonical frames are the negated first's.
ff -f pam_pipe -i "$tmp/canon.pam" -vf negate -f image2pipe -c:v pam -pix_fmt rgb24 - |
  cmp -s - "$tmp/wrist-canon.pam" || { echo "FAIL --apply: second camera not turned alike"; fail=1; }

# Variable frame rate: passthrough keeps one PAM frame per coded frame (the default of
# image2pipe duplicates frames to fill the gap), and the timestamps ffprobe lists line up with
# the records by line number.
ff -f lavfi -i testsrc=size=48x48:rate=10:duration=1 -vf "setpts='if(gte(N,5),PTS+3,PTS)'" \
  -fps_mode passthrough -c:v ffv1 "$tmp/vfr.mkv"
pts "$tmp/vfr.mkv" >"$tmp/vfr.pts"
decode "$tmp/vfr.mkv" | "$canon" -o pam -t "$tmp/vfr.jsonl" >"$tmp/vfr-canon.pam"
check "vfr: records" 10 "$(wc -l <"$tmp/vfr.jsonl")"
check "vfr: timestamps" 10 "$(wc -l <"$tmp/vfr.pts")"
n=$(ff -i "$tmp/vfr.mkv" -f image2pipe -c:v pam - | grep -ac '^ENDHDR$')
[ "$n" -gt 10 ] || { echo "FAIL vfr: without passthrough $n frames (expected duplicates)"; fail=1; }

# A stream cut inside a frame (ffmpeg killed mid-write): exit 2, the frame named, no record
# file, only whole frames on stdout.
head -c 20000 "$tmp/in.pam" >"$tmp/cut.pam"
"$canon" -o pam -t "$tmp/cut.jsonl" "$tmp/cut.pam" >"$tmp/cut-canon.pam" 2>"$tmp/err"
check "cut stream: status" 2 $?
[ ! -e "$tmp/cut.jsonl" ] || { echo "FAIL cut stream: a record file was left"; fail=1; }
case "$(cat "$tmp/err")" in
  eq-canon:*frame\ 3*) ;;
  *) echo "FAIL cut stream: stderr: $(cat "$tmp/err")"; fail=1 ;;
esac
whole=$(frames "$tmp/cut-canon.pam")
size=$(($(wc -c <"$tmp/in.pam") / 12))
check "cut stream: whole frames" "$((whole * size))" "$(wc -c <"$tmp/cut-canon.pam")"

[ "$fail" -eq 0 ] && echo "video_ffmpeg: all checks passed"
exit "$fail"
