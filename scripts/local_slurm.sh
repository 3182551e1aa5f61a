#!/usr/bin/env bash
# A one-node SLURM cluster on this machine (Debian's slurmctld, slurmd and munge), to try the
# cluster path for real: tests/test_slurm.py brings it up and down, and so can you (as root):
#
#   bash scripts/local_slurm.sh install   # apt packages: slurmctld slurmd slurm-client munge
#   bash scripts/local_slurm.sh up        # config, munge, daemons; waits until the node is idle
#   export SLURM_CONF=/tmp/rot_slurm/slurm.conf   # what `up` printed: sbatch, sinfo, ... read it
#   bash scripts/local_slurm.sh status
#   bash scripts/local_slurm.sh down      # cancels its jobs, stops what `up` started
#
# Everything it writes is under $ROT_SLURM_DIR (default /tmp/rot_slurm): slurm.conf with the
# machine's real cores and memory (`slurmd -C`), one partition `debug`, no accounting
# (accounting_storage/none: sacct has nothing to report; docs/cluster.md), state, logs.
# No file under /etc is changed; munge uses the key its package made. Exit status 2 with a
# one-line reason on stderr when a cluster cannot be brought up here (not root, no packages).
set -euo pipefail
DIR=${ROT_SLURM_DIR:-/tmp/rot_slurm}
CONF=$DIR/slurm.conf
export SLURM_CONF=$CONF
PARTITION=debug

die() {
  echo "local_slurm: $*" >&2
  exit 2
}

need_root() { [ "$(id -u)" = 0 ] || die "needs root (slurmd runs jobs as any user)"; }

need_packages() {
  local bin
  for bin in slurmctld slurmd sbatch munged; do
    command -v "$bin" > /dev/null || [ -x "/usr/sbin/$bin" ] ||
      die "$bin not installed: run 'bash scripts/local_slurm.sh install' (apt, as root)"
  done
}

install_packages() {
  need_root
  if command -v sbatch > /dev/null && [ -x /usr/sbin/slurmd ] && [ -x /usr/sbin/munged ]; then
    echo "local_slurm: packages already installed"
    return
  fi
  command -v apt-get > /dev/null || die "no apt-get: install SLURM and munge by hand"
  apt-get update -qq || die "apt-get update failed"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
    slurmctld slurmd slurm-client munge > "${TMPDIR:-/tmp}/local_slurm_apt.log" 2>&1 ||
    die "apt-get install failed (${TMPDIR:-/tmp}/local_slurm_apt.log)"
  echo "local_slurm: installed $(sbatch --version)"
}

write_conf() {
  local node host cpus mem
  node=$(/usr/sbin/slurmd -C | head -1)  # NodeName=<host> CPUs=... RealMemory=<MB>
  host=$(hostname -s)
  cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<< "$node")
  mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<< "$node")
  mkdir -p "$DIR/state" "$DIR/spool" "$DIR/log"
  cat > "$CONF" << EOF
# written by scripts/local_slurm.sh: a one-node cluster on $host
ClusterName=rot-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
# no cgroups (containers), no accounting database
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=$((mem / cpus))
ReturnToService=2
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

node_state() { sinfo -h -N -p "$PARTITION" -o %T 2> /dev/null | head -1; }

up() {
  need_root
  need_packages
  if [ -f "$DIR/slurmctld.pid" ] && kill -0 "$(cat "$DIR/slurmctld.pid")" 2> /dev/null; then
    echo "local_slurm: already up ($CONF)"
    return
  fi
  if pgrep -x slurmctld > /dev/null || pgrep -x slurmd > /dev/null; then
    die "a slurmctld or slurmd not started from $DIR is running: 'down' it (its ROT_SLURM_DIR) first"
  fi
  write_conf
  if ! munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
    install -d -o munge -g munge -m 0755 /run/munge
    runuser -u munge -- /usr/sbin/munged || die "munged did not start"
    touch "$DIR/munged.ours"
  fi
  /usr/sbin/slurmctld || die "slurmctld did not start ($DIR/log/slurmctld.log)"
  /usr/sbin/slurmd || die "slurmd did not start ($DIR/log/slurmd.log)"
  local state=""
  for _ in $(seq 60); do
    state=$(node_state)
    case $state in
      idle*) break ;;
      down* | drain*) scontrol update nodename="$(hostname -s)" state=resume 2> /dev/null || true ;;
    esac
    sleep 1
  done
  case $state in
    idle*) ;;
    *) die "the node is '$state' after 60 s ($DIR/log/slurmd.log, slurmctld.log)" ;;
  esac
  echo "local_slurm: up, partition $PARTITION, $(sinfo -h -N -o '%c CPUs, %m MB') ($CONF)"
  echo "export SLURM_CONF=$CONF"
}

down() {
  [ -f "$CONF" ] || return 0
  scancel --partition="$PARTITION" 2> /dev/null || true
  local name pid
  for name in slurmd slurmctld; do
    if [ -f "$DIR/$name.pid" ]; then
      pid=$(cat "$DIR/$name.pid")
      kill "$pid" 2> /dev/null || true
      for _ in $(seq 20); do kill -0 "$pid" 2> /dev/null || break; sleep 0.5; done
      rm -f "$DIR/$name.pid"
    fi
  done
  if [ -f "$DIR/munged.ours" ]; then
    pkill -u munge -x munged 2> /dev/null || true
    rm -f "$DIR/munged.ours"
  fi
  echo "local_slurm: down"
}

status() {
  [ -f "$CONF" ] || die "not set up ($CONF missing): bash scripts/local_slurm.sh up"
  sinfo
  squeue
}

case ${1:-} in
  install) install_packages ;;
  up) up ;;
  down) down ;;
  status) status ;;
  *) echo "usage: $0 install|up|down|status" >&2; exit 64 ;;
esac
