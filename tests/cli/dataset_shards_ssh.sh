#!/usr/bin/env bash
# eq-dataset's many-hosts recipe (eq-dataset(1), "Many hosts") as it is written there: GNU
# parallel runs one shard per job over ssh on two "hosts", two sshd daemons on 127.0.0.1 on two
# ports (temporary host and client keys, this user's account; nothing outside the temporary
# folder is touched but /run/sshd, made and removed when root needs it and it is missing).
# The outputs equal a single-machine run byte for byte; then a host is killed (its sshd and
# everything under it, SIGKILL) while its job is mid-shard, the shard held up by a FIFO that
# has delivered its first record only, and the same parallel line run again on the host left
# (--resume-failed, eq-dataset --resume) finishes the set with the single run's bytes.
# Exits 77 when sshd, ssh, GNU parallel or the fixtures' packages are missing, or sshd does not
# start here.
set -u
here=$(cd "$(dirname "$0")" && pwd)
tool="$EQ_BIN/eq-dataset"
py=/usr/bin/python3
sshd=/usr/sbin/sshd
tmp=$(mktemp -d)
made_privsep=
sshd_pids=()
feeder=
cleanup() {
  local p
  for p in "${sshd_pids[@]}"; do
    kill_tree "$p"
    wait "$p" 2>/dev/null
  done
  [ -n "$feeder" ] && kill "$feeder" 2>/dev/null
  [ -n "$made_privsep" ] && rmdir /run/sshd 2>/dev/null
  rm -rf "$tmp"
}
# SIGKILL a process and every process under it (a "host" is its sshd and its sessions).
descendants() {
  local c
  for c in $(ps -o pid= --ppid "$1" 2>/dev/null); do
    echo "$c"
    descendants "$c"
  done
}
kill_tree() {
  local all
  all="$1 $(descendants "$1")"
  # shellcheck disable=SC2086
  kill -9 $all 2>/dev/null
}
trap cleanup EXIT
fail=0
skip() { echo "$1" >&2; exit 77; }

"$tool" --list-formats 2>/dev/null | grep -qx rlds ||
  skip "eq-dataset was built without rlds (libprotobuf-dev, protobuf-compiler)"
[ -x "$sshd" ] || skip "sshd is not installed (openssh-server)"
for c in ssh ssh-keygen parallel protoc ps; do
  command -v "$c" >/dev/null || skip "$c is not installed"
done
"$py" -c 'import google.protobuf, numpy, PIL' 2>/dev/null ||
  skip "python3-protobuf, python3-numpy or python3-pil is not installed"

# Two sshd daemons on free ports of 127.0.0.1, in the foreground (-D), logging to files.
ssh-keygen -q -t ed25519 -N '' -f "$tmp/host_key" -C eq-test-host >/dev/null || exit 1
ssh-keygen -q -t ed25519 -N '' -f "$tmp/client_key" -C eq-test-client >/dev/null || exit 1
cp "$tmp/client_key.pub" "$tmp/authorized_keys"
chmod 600 "$tmp/authorized_keys"
if [ "$(id -u)" -eq 0 ] && [ ! -d /run/sshd ]; then
  mkdir -m 755 /run/sshd && made_privsep=1
fi
: >"$tmp/ssh_config"
start_sshd() {  # H PORT: starts daemon H on PORT, its pid in sshd_pid, its Host entry added
  cat >"$tmp/sshd$1.conf" <<EOF
Port $2
ListenAddress 127.0.0.1
HostKey $tmp/host_key
AuthorizedKeysFile $tmp/authorized_keys
PidFile $tmp/sshd$1.pid
UsePAM no
StrictModes no
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
PrintMotd no
EOF
  "$sshd" -D -e -f "$tmp/sshd$1.conf" 2>"$tmp/sshd$1.log" &
  sshd_pid=$!
  cat >>"$tmp/ssh_config" <<EOF
Host host$1
  HostName 127.0.0.1
  Port $2
  IdentityFile $tmp/client_key
  IdentitiesOnly yes
  UserKnownHostsFile /dev/null
  StrictHostKeyChecking no
  BatchMode yes
  LogLevel ERROR
EOF
}
# A port nobody listens on (a connection to it is refused).
free_port() {
  local port
  for _ in $(seq 20); do
    port=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
    (exec 5<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return 0; }
  done
  return 1
}
ports=()
for h in 1 2; do
  port=$(free_port) || skip "no free port on 127.0.0.1"
  start_sshd "$h" "$port"
  sshd_pids+=("$sshd_pid")
  ports+=("$port")
done
# Both listening (or dead), then one login each, at once.
for i in 0 1; do
  for _ in $(seq 100); do
    (exec 5<>"/dev/tcp/127.0.0.1/${ports[$i]}") 2>/dev/null && break
    kill -0 "${sshd_pids[$i]}" 2>/dev/null ||
      skip "sshd does not start here: $(tail -n 1 "$tmp/sshd$((i + 1)).log")"
    sleep 0.02
  done
done
ssh -F "$tmp/ssh_config" host1 true 2>"$tmp/login1.err" &
login1=$!
ssh -F "$tmp/ssh_config" host2 true 2>"$tmp/login2.err" &
login2=$!
for h in 1 2; do
  pid=login$h
  wait "${!pid}" || skip "cannot log in over ssh to 127.0.0.1: $(tail -n 1 "$tmp/login$h.err") $(tail -n 1 "$tmp/sshd$h.log")"
done

args=(rlds -i steps/observation/image -i steps/observation/wrist_image
      -s "$EQ_SOURCE_DIR/examples/libero_step.schema.json")
mkdir "$tmp/py" "$tmp/one" "$tmp/many" "$tmp/killed" "$tmp/stage"
protoc --python_out="$tmp/py" -I "$EQ_SOURCE_DIR/lib/eq/dataset/proto" \
  "$EQ_SOURCE_DIR"/lib/eq/dataset/proto/tensorflow/core/example/{feature,example}.proto || exit 1
"$py" "$here/rlds_fixture.py" make "$tmp/py" "$tmp/in" || exit 1
# Every run reads the shards through stage/ (links to in/), so that they see the same paths.
for f in "$tmp"/in/*; do
  [ -f "$f" ] && ln -s "$f" "$tmp/stage/$(basename "$f")"
done
shards=("$tmp"/stage/libero-train.tfrecord-*)
[ "${#shards[@]}" -eq 2 ] || { echo "FAIL the fixture made ${#shards[@]} shards, not 2"; exit 1; }

# The recipe of eq-dataset(1): one shard per job, one job slot per host, over ssh.
run_hosts() {  # OUT HOSTS JOBLOG
  parallel --will-cite --ssh "ssh -F $tmp/ssh_config" -S "$2" --resume-failed \
    --joblog "$3" --env ASAN_OPTIONS --env UBSAN_OPTIONS \
    "$tool" "${args[@]}" --resume -O "$1" {} ::: "${shards[@]}"
}
same_as_one() {  # DIR LABEL
  local n
  for n in "${shards[@]##*/}" dataset_info.json features.json eq-dataset.json; do
    cmp -s "$tmp/one/$n" "$1/$n" ||
      { echo "FAIL $2: $n differs from the single-machine run"; fail=1; }
    case $n in libero-*)
      cmp -s "$tmp/one/$n.eq.jsonl" "$1/$n.eq.jsonl" ||
        { echo "FAIL $2: $n.eq.jsonl differs from the single-machine run"; fail=1; } ;;
    esac
  done
}

"$tool" "${args[@]}" -O "$tmp/one" "${shards[@]}" || { echo "FAIL the single run failed"; exit 1; }
# The sanitizer build's settings reach the remote shells (parallel --env).
export ASAN_OPTIONS="${ASAN_OPTIONS:-}" UBSAN_OPTIONS="${UBSAN_OPTIONS:-}"
run_hosts "$tmp/many" 1/host1,1/host2 "$tmp/many.log" 2>"$tmp/many.err" ||
  { echo "FAIL the run on two hosts failed: $(head -n 3 "$tmp/many.err")"; fail=1; }
# Both hosts took a job (the joblog's Host column).
used=$(awk 'NR > 1 {print $2}' "$tmp/many.log" | sort -u | tr '\n' ' ')
[ "$used" = "host1 host2 " ] || { echo "FAIL the jobs ran on '$used', not on both hosts"; fail=1; }
same_as_one "$tmp/many" "two hosts"

# A host dies mid-shard: the second shard comes through a FIFO that stops after its first
# record, so the job reading it is mid-shard; the host running that job is killed whole.
held=${shards[1]}
length=$(od -An -t u8 -N 8 "$tmp/in/${held##*/}")
mkfifo "$tmp/fifo"
ln -sfn "$tmp/fifo" "$held"
# The feeder holds the FIFO open for writing after the first record, until it is killed.
(exec 3<>"$tmp/fifo"; head -c "$((16 + length))" "$tmp/in/${held##*/}" >&3; exec sleep 60) &
feeder=$!
run_hosts "$tmp/killed" 1/host1,1/host2 "$tmp/killed.log" 2>"$tmp/killed.err" &
runner=$!
victim=
for _ in $(seq 100); do
  for i in 0 1; do
    for p in $(descendants "${sshd_pids[$i]}"); do
      { tr '\0' ' ' <"/proc/$p/cmdline"; } 2>/dev/null | grep -q -- "${held##*/}" && victim=$i
    done
  done
  [ -n "$victim" ] && break
  sleep 0.05
done
if [ -z "$victim" ]; then
  echo "FAIL no host started the held shard"
  fail=1
else
  sleep 0.3  # the first record is read and worked; the job waits for the second
  kill_tree "${sshd_pids[$victim]}"
  wait "${sshd_pids[$victim]}" 2>/dev/null
fi
wait "$runner" && { echo "FAIL the run with a host killed succeeded"; fail=1; }
kill "$feeder" 2>/dev/null
wait "$feeder" 2>/dev/null
feeder=
[ -e "$tmp/killed/${held##*/}" ] || [ -e "$tmp/killed/${held##*/}.eq.jsonl" ] &&
  { echo "FAIL the killed job left an output under its shard's name"; fail=1; }
cmp -s "$tmp/one/${shards[0]##*/}" "$tmp/killed/${shards[0]##*/}" ||
  { echo "FAIL the shard on the host that lived is not finished"; fail=1; }

# The same line again, on the host that is left: the failed job is run again, the finished
# shard skipped; the set equals the single run's.
ln -sfn "$tmp/in/${held##*/}" "$held"
left=1/host$((2 - ${victim:-1}))
run_hosts "$tmp/killed" "$left" "$tmp/killed.log" 2>"$tmp/resumed.err" ||
  { echo "FAIL the resumed run failed: $(head -n 3 "$tmp/resumed.err")"; fail=1; }
same_as_one "$tmp/killed" "resumed after a host was killed"

[ "$fail" -eq 0 ] && echo "dataset_shards_ssh: all checks passed"
exit "$fail"
