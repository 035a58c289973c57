#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for trying `fisx sweep --launcher slurm` and for
# its tests. Everything it writes lives in DIR (config, state, spool, logs); each cluster gets a
# ClusterName of its own, since slurmctld refuses state saved under another name.
#
#   tests/slurm/cluster.sh up DIR     install slurm-wlm and munge if missing (needs root), start
#                                     munged, slurmctld and slurmd; prints `export SLURM_CONF=...`
#   tests/slurm/cluster.sh down DIR   cancel its jobs, stop its daemons (munged stays: others share it)
#
# No accounting database: `sacct` does not work here, and fisx does not use it.
set -euo pipefail

usage() { echo "usage: $0 up|down DIR" >&2; exit 2; }
[ $# -eq 2 ] || usage
cmd=$1
mkdir -p "$2"
dir=$(cd "$2" && pwd)

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

stop_pidfile() {
  local f=$1
  [ -f "$f" ] || return 0
  local pid
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

case "$cmd" in
up)
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    if [ "$(id -u)" -ne 0 ]; then
      echo "slurm-wlm and munge are not installed; install them (apt-get install slurm-wlm munge) as root" >&2
      exit 1
    fi
    # Clusters brought up at the same moment (parallel tests) install one at a time: apt holds
    # a lock, so a second install would fail rather than wait. The first installs, the rest find it done.
    exec 8>"${TMPDIR:-/tmp}/fisx-slurm-install.lock"
    flock 8
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
      echo "installing slurm-wlm and munge from Debian's packages" >&2
      (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge) >"$dir/apt.log" 2>&1 || {
        echo "apt-get install slurm-wlm munge failed; see $dir/apt.log" >&2
        exit 1
      }
    fi
    flock -u 8
  fi
  # munged: one per machine, run as the munge user, shared by every cluster here. Clusters
  # brought up at the same moment (parallel tests) take turns, or two munged race for the socket.
  exec 9>"${TMPDIR:-/tmp}/fisx-munge-$(id -u).lock"
  flock 9
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    [ -s /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null; }
    chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n | unmunge >/dev/null || { echo "munged did not start" >&2; exit 1; }
  fi
  flock -u 9
  exec 9>&-
  "$0" down "$dir" >/dev/null 2>&1 || true
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.9 }' /proc/meminfo)
  mkdir -p "$dir/state" "$dir/spool"
  cat >"$dir/slurm.conf" <<CONF
# Written by tests/slurm/cluster.sh: one node, this host, $cpus CPUs.
ClusterName=fisx$(date +%s%N | tail -c 9)
SlurmctldHost=$host
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=cred_expire=10
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# Requeued jobs start again soon (a real cluster keeps the defaults).
SchedulerParameters=sched_interval=5,bf_interval=5
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
# Finished jobs stay visible to squeue for 10 minutes (there is no accounting database).
MinJobAge=600
KillWait=15
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  for _ in $(seq 100); do
    if sinfo -h -o '%T' 2>/dev/null | grep -qx idle; then
      echo "export SLURM_CONF=$SLURM_CONF"
      exit 0
    fi
    sleep 0.2
  done
  echo "the cluster did not come up: node state '$(sinfo -h -o '%T' 2>&1)'; see $dir/slurmctld.log and $dir/slurmd.log" >&2
  exit 1
  ;;
down)
  # Cancel what is left (its runs checkpoint), so that no job outlives its cluster.
  if [ -f "$dir/slurm.conf" ] && [ -f "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
    export SLURM_CONF="$dir/slurm.conf"
    jobs=$(squeue -h -o %i 2>/dev/null || true)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for _ in $(seq 100); do [ -z "$(squeue -h -t active -o %i 2>/dev/null)" ] && break; sleep 0.2; done
    fi
  fi
  stop_pidfile "$dir/slurmd.pid"
  stop_pidfile "$dir/slurmctld.pid"
  ;;
*) usage ;;
esac
