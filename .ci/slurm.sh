#!/usr/bin/env bash
# A one-node SLURM on this machine, for the tests of the SLURM profile (run as root).
#
#   bash .ci/slurm.sh start   install what is missing (Debian's slurm-wlm and munge), write a
#                             configuration at SLURM's standard path (so every SLURM command
#                             finds it, inside jobs too), start munged, slurmctld and slurmd
#                             where they are not running, wait until the node is idle
#   bash .ci/slurm.sh stop    stop exactly the daemons that `start` started, and remove the
#                             configuration if `start` wrote it (a configuration left behind
#                             with no controller makes every SLURM client command, and every
#                             Snakemake start with the SLURM executor plugin installed, wait
#                             about 10 s for a controller that is not there)
#
# No accounting storage (no slurmdbd, no database): sacct cannot answer, so the workflow asks
# squeue for the state of its jobs (--slurm-status-command squeue), and MinJobAge keeps a finished
# job visible to squeue for 10 minutes, longer than the executor plugin's status interval.
set -euo pipefail

# what this checkout's `start` started (so `stop` of another checkout, or of a later start that
# found the daemons running, leaves them alone)
STATE="$(cd "$(dirname "$0")" && pwd)/.slurm-started"
CONF=/etc/slurm/slurm.conf
MARK="# written by lv-aeroelastic .ci/slurm.sh"

running() { pgrep -x "$1" >/dev/null 2>&1; }

start_daemon() { # name, its pid file, command...: start it unless it runs; remember that we did
  local name=$1 pidfile=$2 pid=""
  shift 2
  if running "$name"; then
    echo "slurm.sh: $name already runs; leaving it alone"
    return
  fi
  rm -f "$pidfile"
  "$@"
  # the daemon forks: its own pid file names the process that stays
  for _ in $(seq 50); do
    pid=$(cat "$pidfile" 2>/dev/null || true)
    [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null && break
    pid=""
    sleep 0.2
  done
  [ -n "$pid" ] || { echo "slurm.sh: $name did not start (no live pid in $pidfile)" >&2; exit 1; }
  echo "$pid" >"$STATE/$name.pid"
}

write_conf() {
  if [ -f "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
    echo "slurm.sh: $CONF exists and is not ours; using it as it is"
    return
  fi
  local host cpus mem
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(($(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) - 1024))
  mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
  touch "$STATE/conf-written"
  cat >"$CONF" <<EOF
$MARK
ClusterName=lvae
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=pmix
ReturnToService=2
MinJobAge=600
SlurmdTimeout=300
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  # libpmix-dev: the unversioned libpmix.so that SLURM's mpi/pmix plugin opens (MpiDefault
  # pmix, so that `srun` inside a job starts Open MPI ranks)
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null \
    || ! dpkg -s libpmix-dev >/dev/null 2>&1; then
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge libpmix-dev
  fi
  mkdir -p "$STATE"
  if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    chmod 400 /etc/munge/munge.key
  fi
  chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  mkdir -p /run/munge && chown munge:munge /run/munge
  start_daemon munged /run/munge/munged.pid su -s /bin/sh munge -c /usr/sbin/munged
  write_conf
  start_daemon slurmctld /run/slurmctld.pid /usr/sbin/slurmctld
  start_daemon slurmd /run/slurmd.pid /usr/sbin/slurmd
  local host state
  host=$(hostname -s)
  for _ in $(seq 60); do
    state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
    case "$state" in
      idle*|mix*|alloc*) echo "slurm.sh: node $host is $state"; return ;;
      down*|drain*) scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true ;;
    esac
    sleep 1
  done
  echo "slurm.sh: node $host not idle after 60 s (state '$state'); see /var/log/slurm" >&2
  exit 1
}

stop() {
  [ -d "$STATE" ] || return 0
  for name in slurmd slurmctld munged; do
    if [ -f "$STATE/$name.pid" ]; then
      pid=$(cat "$STATE/$name.pid")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
      kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null  # still there after 10 s
      rm -f "$STATE/$name.pid"
      echo "slurm.sh: stopped $name ($pid)"
    fi
  done
  if [ -f "$STATE/conf-written" ]; then
    if grep -qF "$MARK" "$CONF" 2>/dev/null; then
      rm -f "$CONF"
      echo "slurm.sh: removed $CONF (written by start)"
    fi
    rm -f "$STATE/conf-written"
  fi
  rmdir "$STATE" 2>/dev/null || true
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: bash .ci/slurm.sh start|stop" >&2; exit 2 ;;
esac
