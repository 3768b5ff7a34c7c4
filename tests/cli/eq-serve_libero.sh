#!/bin/bash
# OpenVLA-OFT on LIBERO, served: the server un-normalises its chunk before sending it
# (predict_action's _unnormalize_actions), so a client gets the environment's units, and
# eq-serve --preset libero must execute R a: the OFT stand-in (tests/cli/serve/standin_http.py,
# with LIBERO-like q01/q99 statistics) behind eq-serve, the scene and its quarter turns sent by
# OFT's get_action_from_server; checked against oracle.py (plain-Python rotations written from
# the formulas, not eq-tools): every executed chunk is the world turn about +z of the turn-0
# chunk (position delta turned, axis-angle delta conjugated, gripper kept), and each logged step
# is Rz(theta) of the server's canonical chunk with theta read from the record's from_canonical;
# the answers stay float64 ("<f8") lists of 8 x 7; the approximation is said once at start and
# every logged step is marked "eq_approximate" (issue 26, items 1 and 2; 9 for the dtypes). The
# normalised preset (openvla-libero) executes N R N^-1 a, 0.1 or more away from R a here (why
# served chunks need libero), and eq-serve warns about it. Then the normalised form where it
# belongs, the model's raw output through eq-uncanon --preset openvla-libero: n' = N(R(N^-1 n))
# with OFT's own formulas, and eq-uncanon --preset libero on the same chunk un-normalised: R a.
here=${EQ_SOURCE_DIR:?}/tests/cli/serve
source "$here/common.inc"
need_serve

py -c 'import json, policy; print(json.dumps(policy.LIBERO_STATS))' >"$tmp/stats.json"
start_standin standin_http.py openvla-oft --platform libero --stats "$tmp/stats.json"
server=http://127.0.0.1:$server_port
start_proxy -p openvla-oft -u "$server" -g C4 --preset libero --log "$tmp/log"
served=$proxy
start_proxy -p openvla-oft -u "$server" -g C4 --preset openvla-libero --bounds "$tmp/stats.json"
normalised=$proxy
normalised_err=$proxy_err

py - "$served" "$normalised" "$server" "$tmp/stats.json" <<'PY' || fail "the served chunks are not R a"
import json, math, sys
import requests
import client_http, oracle

served, normalised, server, stats = sys.argv[1:5]
stats = json.load(open(stats))["libero_spatial_no_noops"]["action"]

def chunk(url, k):
    answer = client_http.get_action_from_server(client_http.libero_observation(k), url + "/act")
    assert isinstance(answer, list) and len(answer) == 8, answer
    for a in answer:
        assert a.dtype.str == "<f8" and a.shape == (7,), (a.dtype, a.shape)
    return [[float(x) for x in a] for a in answer]

raw = requests.post(served + "/act", json=client_http.libero_observation(1)).text
assert raw.count('"dtype": "<f8"') + raw.count('"dtype":"<f8"') == 8, raw[:300]
base = chunk(served, 0)
worst = 0.0
for k in (1, 2, 3):
    got = chunk(served, k)
    for row, want_from in zip(got, base):
        worst = max(worst, oracle.gap(row, oracle.libero_turn(want_from, k * math.pi / 2)))
if worst > 1e-9:
    sys.exit(f"a quarter turn of the scene is not a quarter turn of the served chunk: off by {worst}")
bare = max(oracle.gap(r, oracle.libero_turn(b, math.pi / 2))
           for r, b in zip(chunk(server, 1), chunk(server, 0)))
if bare < 1e-3:
    sys.exit(f"the bare policy looks equivariant ({bare}): the test would prove nothing")
# The normalised preset on served chunks: N R N^-1 a, not R a.
mask = stats["mask"]
off = 0.0
for k in (1, 2, 3):
    got = chunk(normalised, k)
    for row, b in zip(got, base):
        want = oracle.libero_turn(b, k * math.pi / 2)
        off = max(off, oracle.gap(row, want))
if off < 0.1:
    sys.exit(f"the normalised preset is only {off} away from R a: the test would prove nothing")
print(f"served: R a within {worst:.1e}; bare policy off by {bare:.3f}; openvla-libero off by {off:.3f}")
PY

stop_proxy TERM
[ "$proxy_status" -eq 0 ] || fail "eq-serve exited $proxy_status after SIGTERM"
grep -q "the schema un-normalises the actions before turning them" "$normalised_err" ||
  fail "no warning about a normalised schema in front of a server"
served_err=$tmp/proxy.1.err
[ "$(grep -c "the world map is an approximation: LIBERO's agent view" "$served_err")" -eq 1 ] ||
  fail "the approximation is not said once at start"
kill "${pids[1]}"
wait "${pids[1]}" 2>/dev/null || true
[ "$(wc -l <"$tmp/log/steps.jsonl")" -eq 5 ] || fail "$(wc -l <"$tmp/log/steps.jsonl") log lines, not 5"
py - "$tmp/log/steps.jsonl" <<'PY' || fail "a logged step is not Rz(theta) of the server's chunk"
import json, sys
import oracle
for n, line in enumerate(open(sys.argv[1]), 1):
    step = json.loads(line)
    assert step.get("eq_approximate") is True, f"step {n} is not marked eq_approximate"
    theta = oracle.world_angle(step["transform"]["from_canonical"])
    for got, canonical in zip(step["executed_action"]["actions"], step["canonical_action"]["actions"]):
        gap = oracle.gap(got, oracle.libero_turn(canonical, theta))
        assert gap < 1e-9, f"step {n}: executed {got}, R(theta = {theta}) a = {oracle.libero_turn(canonical, theta)}"
PY
eq-check runs -g C4 -s "$tmp/log/schema.json" "$tmp/log/steps.jsonl" >"$tmp/audit" 2>&1 ||
  fail "the audit of the log failed: $(cat "$tmp/audit")"

# The normalised form, where actions are normalised: the model's raw output through eq-uncanon,
# with the records of the served steps (eq-canon's, elements 0 to 3).
py - "$tmp/log/steps.jsonl" "$tmp/stats.json" "$tmp" <<'PY' || fail "the normalised form is not N R N^-1"
import json, subprocess, sys
import oracle
log, stats, tmp = sys.argv[1:4]
bounds = json.load(open(stats))["libero_spatial_no_noops"]["action"]
q01, q99, mask = bounds["q01"], bounds["q99"], bounds["mask"]
normalised = [[0.3, -0.5, 0.1, 0.2, -0.4, 0.6, 0.9], [-0.7, 0.2, -0.3, 0.0, 0.5, -0.2, 0.1]]
elements = set()
for n, line in enumerate(open(log)):
    record = json.loads(line)["transform"]
    elements.add(record["element"])
    json.dump(record, open(f"{tmp}/r{n}.json", "w"))
    theta = oracle.world_angle(record["from_canonical"])

    def run(preset, actions, *extra):
        out = subprocess.run(["eq-uncanon", "--preset", preset, *extra, "-t", f"{tmp}/r{n}.json"],
                             input=json.dumps({"actions": actions}), capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout)

    got = run("openvla-libero", normalised, "--bounds", stats)
    for row, n_row in zip(got["actions"], normalised):
        a = oracle.oft_unnormalize(n_row, q01, q99, mask)
        want = oracle.oft_normalize(oracle.libero_turn(a, theta), q01, q99, mask)
        assert oracle.gap(row, want) < 1e-9, (theta, row, want)
    assert got.get("eq_approximate") is True
    env = [oracle.oft_unnormalize(r, q01, q99, mask) for r in normalised]
    got = run("libero", env)
    for row, a in zip(got["actions"], env):
        assert oracle.gap(row, oracle.libero_turn(a, theta)) < 1e-9, (theta, row)
assert elements == {0, 1, 2, 3}, elements
print("normalised form N R N^-1 n, env units R a, on the four elements")
PY
echo "ok: eq-serve --preset libero executes R a on OpenVLA-OFT's served chunks; openvla-libero is N R N^-1 on normalised ones"
