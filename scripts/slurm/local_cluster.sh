#!/usr/bin/env bash
# A one-node Slurm cluster on localhost, for trying the job-array recipe (scripts/test_cluster.sh).
# Debian's slurm-wlm and munge (scripts/setup.sh installs them); run as root. munged, slurmctld
# and slurmd run in the foreground (-F, -D), started in the background of this script: no systemd,
# nothing under /etc or /run. Everything (munge key, slurm.conf, state, logs) is in DIR.
#
# Usage: scripts/slurm/local_cluster.sh start DIR   starts the daemons, waits until the node is
#                                                    idle, writes DIR/env (source it: SLURM_CONF)
#        scripts/slurm/local_cluster.sh stop DIR    stops the daemons started in DIR (their pids)
# Ports: MGTCAL_SLURM_PORT (default 16817) for slurmctld, the next one for slurmd.
set -euo pipefail
action=${1:?usage: local_cluster.sh start|stop DIR}
dir=${2:?usage: local_cluster.sh start|stop DIR}

stop() {
  [[ -f $dir/pids ]] || return 0
  # slurmd first (it may still be starting jobs), then slurmctld, then munged.
  for name in slurmd slurmctld munged; do
    pid=$(awk -v n="$name" '$1 == n {print $2}' "$dir/pids")
    [[ -n $pid ]] && kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -f "$dir/pids"
}

if [[ $action == stop ]]; then stop; exit 0; fi
[[ $action == start ]] || { echo "usage: local_cluster.sh start|stop DIR" >&2; exit 2; }
[[ $(id -u) == 0 ]] || { echo "local_cluster.sh: run as root (slurmd starts jobs as their users)" >&2; exit 2; }
for tool in munged slurmctld slurmd sinfo; do
  command -v "$tool" >/dev/null || { echo "local_cluster.sh: $tool not found; run scripts/setup.sh" >&2; exit 2; }
done
[[ -f $dir/pids ]] && { echo "local_cluster.sh: $dir already has a cluster running (stop it first)" >&2; exit 2; }

mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
chmod 0700 "$dir"
mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
chmod 0700 "$dir/munge"
port=${MGTCAL_SLURM_PORT:-16817}
node=$(hostname -s)
cpus=$(nproc)
memory_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)

# munge: a fresh key; its own socket, pid and seed files.
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 0400 "$dir/munge/munge.key"
socket=$dir/munge/munge.socket

cat >"$dir/slurm.conf" <<CONF
ClusterName=mgtcal-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
MinJobAge=300
MaxArraySize=1001
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=NO
CONF
cat >"$dir/env" <<ENV
export SLURM_CONF=$dir/slurm.conf
ENV
export SLURM_CONF=$dir/slurm.conf

: >"$dir/pids"
munged --foreground --force --key-file="$dir/munge/munge.key" --socket="$socket" \
  --pid-file="$dir/munge/munged.pid" --seed-file="$dir/munge/munged.seed" \
  --log-file="$dir/log/munged.log" >"$dir/log/munged.out" 2>&1 &
echo "munged $!" >>"$dir/pids"
for _ in $(seq 50); do [[ -S $socket ]] && break; sleep 0.1; done
[[ -S $socket ]] || { echo "local_cluster.sh: munged did not start; see $dir/log/munged.*" >&2; stop; exit 1; }

slurmctld -D -i -f "$dir/slurm.conf" >"$dir/log/slurmctld.out" 2>&1 &
echo "slurmctld $!" >>"$dir/pids"
slurmd -D -f "$dir/slurm.conf" >"$dir/log/slurmd.out" 2>&1 &
echo "slurmd $!" >>"$dir/pids"

# Ready when the node is idle.
for _ in $(seq 150); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -1 || true)
  [[ $state == idle ]] && { echo "local_cluster.sh: node $node idle ($cpus CPUs); source $dir/env"; exit 0; }
  sleep 0.2
done
echo "local_cluster.sh: the node did not become idle (state '${state:-none}'); see $dir/log/" >&2
tail -5 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
stop
exit 1
