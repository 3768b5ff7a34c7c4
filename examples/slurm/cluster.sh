#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying eq-dataset's job arrays (canon.sbatch,
# run.sh) and for tests/cli/dataset_slurm.sh. Needs root and Debian's slurm-wlm and munge.
#
#   cluster.sh start DIR [CPUS]   makes DIR (it must not exist), writes a munge key and a
#                                 slurm.conf there, starts munged, slurmctld and slurmd on free
#                                 ports of 127.0.0.1 (node `hostname -s`, CPUS CPUs, default 2,
#                                 one partition "eq"), waits until the node is idle, and prints
#                                 the line that points Slurm's commands at it:
#                                 export SLURM_CONF=DIR/slurm.conf
#   cluster.sh stop DIR           stops the three daemons (by their pid files; SIGKILL after
#                                 10 s) and removes DIR
#
# Nothing outside DIR is read or written: no /etc/slurm, /etc/munge or systemd unit is touched,
# the daemons' state, spool, logs, pid files and munge socket are all in DIR. Accounting is off
# (no slurmdbd), so sacct knows nothing: the tasks' exit status is in files (canon.sbatch).
# start exits 2 with one line on stderr when a daemon does not come up (its log's last line).
set -u
me=${0##*/}
die() { echo "$me: $*" >&2; exit 2; }

# A port nobody listens on (a connection to it is refused).
free_port() {
  local port _
  for _ in $(seq 40); do
    port=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
    (exec 5<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return 0; }
  done
  return 1
}

# Stops the daemons of the pid files given (SIGTERM to all at once, each takes about 2 s;
# SIGKILL to those still there after 10 s).
stop_daemons() {  # PIDFILE...
  local pids=() f p _
  for f in "$@"; do
    [ -s "$f" ] && p=$(cat "$f") && kill "$p" 2>/dev/null && pids+=("$p")
  done
  [ "${#pids[@]}" -eq 0 ] && return 0
  for _ in $(seq 100); do
    for p in "${pids[@]}"; do
      kill -0 "$p" 2>/dev/null && break
      p=
    done
    [ -z "${p:-}" ] && return 0
    sleep 0.1
  done
  kill -9 "${pids[@]}" 2>/dev/null
}

start() {  # DIR CPUS
  local dir=$1 cpus=$2 node ctld_port slurmd_port _
  [ "$(id -u)" -eq 0 ] || die "the daemons run as root here (SlurmUser=root): run as root"
  for c in munged slurmctld slurmd sinfo; do
    command -v "$c" >/dev/null || [ -x "/usr/sbin/$c" ] || die "$c is not installed (slurm-wlm, munge)"
  done
  [ -e "$dir" ] && die "$dir exists already: give a new folder"
  mkdir -p "$dir"/{state,spool,log,run} || die "cannot make $dir"
  dir=$(cd "$dir" && pwd)
  chmod 700 "$dir"
  node=$(hostname -s)
  ctld_port=$(free_port) && slurmd_port=$(free_port) || die "no free port on 127.0.0.1"
  [ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$((ctld_port + 1))

  # munge: a fresh 1 KiB key, its socket in DIR.
  head -c 1024 /dev/urandom >"$dir/munge.key" && chmod 400 "$dir/munge.key"
  PATH=$PATH:/usr/sbin munged --key-file "$dir/munge.key" --socket "$dir/run/munge.socket" \
    --pid-file "$dir/run/munged.pid" --log-file "$dir/log/munged.log" \
    --seed-file "$dir/state/munged.seed" --force 2>>"$dir/log/munged.log" ||
    die "munged does not start: $(tail -n 1 "$dir/log/munged.log")"

  cat >"$dir/slurm.conf" <<EOF
ClusterName=eq
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/run/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
KillWait=2
MinJobAge=30
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=eq Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
EOF
  export SLURM_CONF=$dir/slurm.conf
  PATH=$PATH:/usr/sbin slurmctld -i 2>>"$dir/log/slurmctld.log" ||
    die "slurmctld does not start: $(tail -n 1 "$dir/log/slurmctld.log")"
  PATH=$PATH:/usr/sbin slurmd 2>>"$dir/log/slurmd.log" ||
    die "slurmd does not start: $(tail -n 1 "$dir/log/slurmd.log")"
  for _ in $(seq 150); do
    [ "$(sinfo -h -n "$node" -o %t 2>/dev/null)" = idle ] && {
      echo "export SLURM_CONF=$dir/slurm.conf"
      return 0
    }
    sleep 0.1
  done
  die "the node does not become idle in 15 s: $(tail -n 1 "$dir/log/slurmd.log")"
}

stop() {  # DIR
  local dir=$1
  [ -d "$dir" ] || return 0
  [ -f "$dir/slurm.conf" ] || die "$dir holds no cluster of $me (no slurm.conf): not removing it"
  stop_daemons "$dir"/run/{slurmd,slurmctld,munged}.pid
  rm -rf "$dir"
}

case "${1:-}" in
  start) [ $# -ge 2 ] || die "usage: $me start DIR [CPUS]"; start "$2" "${3:-2}" ;;
  stop) [ $# -eq 2 ] || die "usage: $me stop DIR"; stop "$2" ;;
  *) die "usage: $me start DIR [CPUS] | stop DIR" ;;
esac
