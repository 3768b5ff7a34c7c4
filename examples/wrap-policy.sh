#!/bin/bash
# wrap-policy.sh: make a policy equivariant by wrapping it in eq-canon and eq-uncanon.
#
#   examples/wrap-policy.sh [SCENE]      (default: examples/scenes/scene-a.png)
#
# The pipeline a user writes around any policy that reads an image on stdin and prints a JSON
# action: canonicalize the observation (keeping the transform record), run the policy on the
# canonical image, and map its action back to the original frame with the record. It prints
# the action in the original frame.
#
# Then it shows what that buys: it turns the scene a quarter turn by hand (numpy's rot90, CCW as
# displayed), runs the same pipeline on the turned scene, and checks that the action came out
# turned by hand too: a pick point (x, y) of a W x H scene becomes (y, W - 1 - x) and the angle
# grows by pi/2. It exits 0 when it does, 1 when it does not, 2 on trouble.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
[ -n "${EQ_BIN:-}" ] && PATH="$EQ_BIN:$PATH"
command -v eq-canon >/dev/null || PATH="$here/../build:$PATH"
for tool in eq-canon eq-uncanon; do
  command -v "$tool" >/dev/null || { echo "wrap-policy.sh: $tool is not on PATH (set EQ_BIN)" >&2; exit 2; }
done
python=/usr/bin/python3
policy="$here/policy/pick_policy.py"
schema="$here/pick.schema.json"
scene="${1:-$here/scenes/scene-a.png}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The wrapped policy: eq-canon | policy | eq-uncanon.
wrapped() {  # IMAGE OUTPUT-NAME
  eq-canon -g C4 -t "$tmp/$2.t.json" "$1" > "$tmp/$2.canon.png"
  "$policy" < "$tmp/$2.canon.png" > "$tmp/$2.a.json"
  eq-uncanon -t "$tmp/$2.t.json" -s "$schema" "$tmp/$2.a.json"
}

wrapped "$scene" scene | tee "$tmp/scene.json"

# The scene turned by a quarter turn, independently of eq-tools, written as a PPM.
"$python" - "$scene" "$tmp/turned.ppm" "$here/policy" <<'PY'
import sys
sys.path.insert(0, sys.argv[3])
import numpy as np
import pick_policy
image = pick_policy.decode_image(open(sys.argv[1], "rb").read())[:, :, :3]
turned = np.ascontiguousarray(np.rot90(image))
with open(sys.argv[2], "wb") as out:
    out.write(b"P6\n%d %d\n255\n" % (turned.shape[1], turned.shape[0]) + turned.tobytes())
PY
wrapped "$tmp/turned.ppm" turned > "$tmp/turned.json"

"$python" - "$scene" "$tmp/scene.json" "$tmp/turned.json" "$here/policy" <<'PY'
import json, math, sys
sys.path.insert(0, sys.argv[4])
import pick_policy
width = pick_policy.decode_image(open(sys.argv[1], "rb").read()).shape[1]
a = json.load(open(sys.argv[2]))
b = json.load(open(sys.argv[3]))
x, y = a["pick"]
expected = {"pick": [y, width - 1 - x], "angle": a["angle"] + math.pi / 2}
turn = math.remainder(b["angle"] - expected["angle"], 2 * math.pi)
ok = math.dist(b["pick"], expected["pick"]) < 1e-9 and abs(turn) < 1e-9
print("turned scene: %s, expected %s: %s" % (json.dumps(b), json.dumps(expected),
                                              "equivariant" if ok else "NOT equivariant"))
sys.exit(0 if ok else 1)
PY
