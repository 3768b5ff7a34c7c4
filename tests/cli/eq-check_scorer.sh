#!/bin/bash
# eq-check scorer: the built-in scorer and external scorer programs, equivariant (exit 0), wired
# wrongly (activations taken for scores: exit 1, on exactly the elements the algebra predicts),
# and broken (crash, garbage, wrong count, hang: exit 2).
set -euo pipefail
PATH="${EQ_BIN:+$EQ_BIN:}$PATH"
src=${EQ_SOURCE_DIR:?}
scenes=$src/examples/scenes
python=/usr/bin/python3
data=/usr/lib/python3/dist-packages/skimage/data
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
status_of() { set +e; "$@" >"$tmp/out" 2>"$tmp/err"; status=$?; set -e; }

# The built-in scorer on the scenes and on photos: exactly equivariant on exact groups.
for group in C2 C4 D4; do
  status_of eq-check scorer -g "$group" "$scenes"/scene-*.png "$data/coins.png"
  [ "$status" -eq 0 ] || { cat "$tmp/out" "$tmp/err"; fail "moments $group: exit $status"; }
  grep -q "^verdict: pass: equivariant" "$tmp/out" || fail "moments $group: no pass verdict"
done
cat "$tmp/out"
# Interpolated: small deviations, judged by the tolerance.
status_of eq-check scorer -g C8 --canvas diagonal --tolerance 0 "$scenes/scene-b.png"
[ "$status" -eq 1 ] || fail "C8 with tolerance 0: exit $status"
status_of eq-check scorer -g C8 --canvas diagonal --score-tolerance 0.05 "$scenes/scene-b.png"
[ "$status" -eq 0 ] || fail "C8 with tolerance 0.05: exit $status"

# The example scorer that eq-canon --scores uses (netpbm frames in): equivariant, since it
# scores each element image on its own.
status_of eq-check scorer -g D4 --scorer-format pam "$scenes/scene-a.png" "$data/camera.png" \
  -- "$src/examples/scorers/top_light.py" -n 8
[ "$status" -eq 0 ] || { cat "$tmp/out" "$tmp/err"; fail "top_light.py: exit $status"; }
grep -q "scorer command:.*top_light.py" "$tmp/out" || fail "the report does not name the command"

# An orientation "network": its activation a_k is how bright the top half of element k^-1 is,
# so a_k(g.I) = a_{k-g}(I). Printed as scores, that is wrong; with --activations it is right.
cat >"$tmp/orient.py" <<PY
#!/usr/bin/python3
import json, sys
sys.path.insert(0, "$src/examples/policy")
import pick_policy
data = sys.stdin.buffer.read()
end = b"IEND\xaeB\x60\x82"
frames = [part + end for part in data.split(end) if part]
images = [pick_policy.decode_image(f).astype(float) for f in frames]
n = len(images)
def top(im):
    h = im.shape[0]
    return float(im[: h // 2].mean() - im[(h + 1) // 2 :].mean())
print(json.dumps([top(images[(-k) % n]) for k in range(n)]))
PY
chmod +x "$tmp/orient.py"
status_of eq-check scorer -g C4 --json "$scenes/scene-a.png" "$scenes/scene-c.png" -- "$tmp/orient.py"
[ "$status" -eq 1 ] || { cat "$tmp/err"; fail "activations as scores: exit $status, wanted 1"; }
"$python" - "$tmp/out" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["check"] == "scorer" and r["pass"] is False, r
beyond = [e["beyond"] for e in r["elements"]]
assert beyond == [0, 2, 0, 2], beyond  # a_{k-g} == a_{k+g} exactly when 2g = 0 mod 4
for e in r["elements"]:
    if e["beyond"]:
        w = e["worst"]
        assert abs(abs(w["found"] - w["expected"]) - e["max_deviation"]) < 1e-12, e
        assert w["jg"] == (w["j"] + e["element"]) % 4, e
PY
status_of eq-check scorer -g C4 --activations "$scenes/scene-a.png" "$scenes/scene-c.png" -- "$tmp/orient.py"
[ "$status" -eq 0 ] || { cat "$tmp/out" "$tmp/err"; fail "with --activations: exit $status"; }
status_of eq-check scorer -g C4 "$scenes/scene-a.png" -- "$tmp/orient.py"
grep -q "^worst g = 1 (90 deg): .*scene-a.png: s_" "$tmp/out" || { cat "$tmp/out"; fail "no worst case line"; }

# Broken scorers are trouble (exit 2), named, with nothing on stdout.
printf '#!/bin/sh\ncat >/dev/null; echo "CUDA out of memory" >&2; kill -SEGV $$\n' >"$tmp/crash"
printf '#!/bin/sh\ncat >/dev/null; echo "scores: 1 2 3 4"\n' >"$tmp/garbage"
printf '#!/bin/sh\ncat >/dev/null; echo "[1, 2, 3]"\n' >"$tmp/three"
printf '#!/bin/sh\ncat >/dev/null; sleep 20\n' >"$tmp/hang"
printf '#!/bin/sh\ncat >/dev/null\n' >"$tmp/silent"
chmod +x "$tmp"/crash "$tmp"/garbage "$tmp"/three "$tmp"/hang "$tmp"/silent
expect_trouble() {
  local text=$1
  shift
  status_of "$@"
  [ "$status" -eq 2 ] || fail "$*: exit $status, wanted 2"
  [ ! -s "$tmp/out" ] || fail "$*: stdout not empty"
  grep -q -- "$text" "$tmp/err" || { cat "$tmp/err"; fail "$*: stderr lacks '$text'"; }
  echo "ok: $(head -n 1 "$tmp/err")"
}
scene=$scenes/scene-a.png
expect_trouble "killed by signal 11.*CUDA out of memory" eq-check scorer "$scene" -- "$tmp/crash"
expect_trouble 'printed "scores: 1 2 3 4", which is not 4 numbers' eq-check scorer "$scene" -- "$tmp/garbage"
expect_trouble 'printed "\[1, 2, 3\]", which is not 4 numbers' eq-check scorer "$scene" -- "$tmp/three"
expect_trouble 'printed "", which is not 4 numbers' eq-check scorer "$scene" -- "$tmp/silent"
expect_trouble "timed out after 0.5 s" eq-check scorer --timeout 0.5 "$scene" -- "$tmp/hang"
expect_trouble "either -m SCORER or -- COMMAND" eq-check scorer -m moments "$scene" -- "$tmp/orient.py"
expect_trouble "are for a scorer command" eq-check scorer --activations "$scene"
expect_trouble "no scorer command given" eq-check scorer "$scene" --
expect_trouble "'gif'" eq-check scorer --scorer-format gif "$scene" -- "$tmp/orient.py"
expect_trouble "'-1'" eq-check scorer --tolerance -1 "$scene"
echo "eq-check scorer: all good"
