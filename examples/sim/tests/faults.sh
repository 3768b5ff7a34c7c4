#!/bin/bash
# The closed loop's faults, with a stand-in policy (fake_policy.py): a malformed action line (one
# line naming the step, the episode a failure, the run goes on with the same policy), a policy
# that dies (the episode fails, the policy is restarted), one that hangs (the step's timeout,
# its process group killed, restarted), an extra line, the same faults behind the wrapped
# pipeline (eq-canon | policy | eq-uncanon), and an interrupted run (every episode in the log is
# whole: its step log, observations and summary line). About 50 s (two 10 s timeouts).
. "$(dirname "$0")/common.inc"
fake=$sim/tests/fake_policy.py
echo '{"fields":[{"path":"/pick","type":"pixel_point"},{"path":"/place","type":"pixel_point"},{"path":"/yaw","type":"invariant"}]}' > "$tmp/schema.json"
"$tabletop" scenes --seed 5 --count 3 > "$tmp/scenes.jsonl"

# check_run DIR FAULTY_EPISODE STARTS PATTERN: the run played 3 episodes, only FAULTY_EPISODE has a
# fault (matching PATTERN, also the one stderr line), the policy was started STARTS times.
check_run() {
  local dir=$1 faulty=$2 starts=$3 pattern=$4
  [ "$status" = 0 ] || fail "$dir: exit $status: $(cat "$tmp/err")"
  [ "$(grep -c '^tabletop: episode' "$tmp/err")" = 1 ] || fail "$dir: not one fault line: $(cat "$tmp/err")"
  grep -q "^tabletop: episode $faulty (.*) step [0-9]*: .*$pattern" "$tmp/err" \
    || fail "$dir: the fault line does not name the step and '$pattern': $(cat "$tmp/err")"
  "$python" - "$tmp/$dir" "$faulty" "$starts" "$tmp/out" <<'PY' || fail "$dir: the run's files are wrong"
import json, os, sys
folder, faulty, starts, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
episodes = [json.loads(l) for l in open(folder + "/episodes.jsonl")]
assert [e["episode"] for e in episodes] == [0, 1, 2], episodes
for e in episodes:
    assert (e["fault"] is not None) == (e["episode"] == faulty), e
    assert e["success"] is False, e
    assert os.path.exists(os.path.join(folder, e["log"])), e
    assert os.path.exists(os.path.join(folder, e["final_observation"])), e
    if e["episode"] != faulty:
        assert e["actions"] == 4, e  # K + 2 actions, then the episode fails
summary = json.loads(open(out).read())
assert summary == {"episodes": 3, "successes": 0, "faults": 1, "starts": starts}, summary
assert not [f for f in os.listdir(folder + "/log") if ".tmp" in f], os.listdir(folder + "/log")
PY
}

# Raw: the policy's own line is checked; the stream stays in step, so no restart.
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/garbage" --timeout 10 -- "$python" "$fake" --garbage-at 2
check_run garbage 0 1 "answered 'this is not an action', which is not an action: it is not JSON"
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/missing" --timeout 10 -- "$python" "$fake" --missing-at 6
check_run missing 1 1 'its "place" is not \[x, y\]'
# Dies: restarted, and the next episodes run.
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/crash" --timeout 10 -- "$python" "$fake" --crash-at 3 --once "$tmp/crash.once" --log-starts "$tmp/crash.starts"
check_run crash 0 2 "exited with status 3"
[ "$(wc -l < "$tmp/crash.starts")" = 2 ] || fail "the policy was not restarted once after it died"
# Hangs: the step's timeout, then restarted.
start=$(date +%s)
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/hang" --timeout 10 -- "$python" "$fake" --sleep-at 5:120 --once "$tmp/hang.once"
check_run hang 1 2 "timed out after 10 s"
[ $(( $(date +%s) - start )) -lt 100 ] || fail "a hanging policy held the run for more than 100 s"
# Two lines for one frame: out of step, restarted.
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/extra" --timeout 10 -- "$python" "$fake" --extra-line-at 2 --once "$tmp/extra.once"
check_run extra 0 2 "two lines"

# Wrapped: the same faults behind eq-canon | policy | eq-uncanon.
wrap=(--canon "-g C4 -m moments" --schema "$tmp/schema.json" --eq-bin "$EQ_BIN")
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/wgarbage" --timeout 10 "${wrap[@]}" -- "$python" "$fake" --garbage-at 2 --once "$tmp/wgarbage.once"
check_run wgarbage 0 2 "answered 'this is not an action', which is not an action"
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/wcrash" --timeout 10 "${wrap[@]}" -- "$python" "$fake" --crash-at 5 --once "$tmp/wcrash.once"
check_run wcrash 1 2 "closed its standard output\|exited"
status_of "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/whang" --timeout 10 "${wrap[@]}" -- "$python" "$fake" --sleep-at 1:120 --once "$tmp/whang.once"
check_run whang 0 2 "timed out after 10 s"

# A run folder that holds a run is refused (nothing is overwritten).
expect_bad "a used run folder" "$tabletop" run --scenes "$tmp/scenes.jsonl" -O "$tmp/garbage" -- "$python" "$fake"

# Interrupted: SIGTERM in the middle of an episode; what is logged is whole episodes only.
"$tabletop" scenes --seed 6 --count 40 > "$tmp/many.jsonl"
"$tabletop" run --scenes "$tmp/many.jsonl" -O "$tmp/cut" --timeout 30 -- "$python" "$fake" --sleep-at 14:30 > "$tmp/out" 2> "$tmp/err" &
pid=$!
for _ in $(seq 100); do  # until the policy sleeps in episode 3 (frames 13 to 16)
  [ -f "$tmp/cut/episodes.jsonl" ] && [ "$(wc -l < "$tmp/cut/episodes.jsonl")" -ge 3 ] && break
  sleep 0.2
done
sleep 1
kill -TERM "$pid"
set +e; wait "$pid"; status=$?; set -e
[ "$status" = 130 ] || fail "an interrupted run exited $status, not 130: $(cat "$tmp/err")"
"$python" - "$tmp/cut" <<'PY' || fail "the interrupted run's log is not whole episodes"
import json, os, sys
folder = sys.argv[1]
episodes = [json.loads(l) for l in open(folder + "/episodes.jsonl")]
assert len(episodes) == 3, len(episodes)
logged = set()
for e in episodes:
    steps = [json.loads(l) for l in open(os.path.join(folder, e["log"]))]
    assert [s["step"] for s in steps] == list(range(1, e["actions"] + 1)), e
    for s in steps:
        assert os.path.exists(os.path.join(folder, "log", s["observation"])), s
        logged.add(s["observation"])
    logged.add(os.path.basename(e["final_observation"]))
    logged.add(os.path.basename(e["log"]))
files = set(os.listdir(folder + "/log"))
assert files == logged, ("files of an unfinished episode", sorted(files - logged))
PY
echo "faults: ok"
