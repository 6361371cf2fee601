#!/usr/bin/env bash
# Brings up a single-node Slurm on this machine, for tests and trials: a
# munged, a slurmctld and a slurmd with a slurm.conf for localhost, all state
# under STATE_DIR. Prints the line to export SLURM_CONF. Needs root and the
# Debian packages slurm-wlm and munge (scripts/setup.sh installs them).
#   eval "$(bash scripts/slurm/start_local_slurm.sh /tmp/slurm-state)"
#   bash scripts/slurm/stop_local_slurm.sh /tmp/slurm-state
# SBW_SLURM_PORT (default 6917): slurmctld's port, slurmd's is the next one;
# two of these clusters on one machine need different ports.
set -euo pipefail
state=${1:?usage: start_local_slurm.sh STATE_DIR}
mkdir -p "$state"/{ctld,slurmd}
state=$(cd "$state" && pwd)
cpus=$(nproc)
port=${SBW_SLURM_PORT:-6917}

# munge: one key for this machine (the Debian package makes /etc/munge/munge.key).
if [[ ! -s /etc/munge/munge.key ]]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  chmod 400 /etc/munge/munge.key
fi
mkdir -p /run/munge /var/log/munge /var/lib/munge
if ! pgrep -x munged > /dev/null; then
  munged --force > /dev/null 2>&1 || { echo "munged did not start" >&2; exit 1; }
fi

cat > "$state/slurm.conf" << CONF
ClusterName=sbwlocal$port
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmdSpoolDir=$state/slurmd
StateSaveLocation=$state/ctld
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
NodeName=localhost CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF

# Another cluster on these ports would answer our commands: refuse instead.
if ss -ltn 2>/dev/null | awk '{print $4}' | grep -qE ":($port|$((port + 1)))\$"; then
  echo "port $port or $((port + 1)) is in use (another Slurm of this script?); set SBW_SLURM_PORT" >&2
  exit 1
fi
export SLURM_CONF=$state/slurm.conf
slurmctld -f "$SLURM_CONF" > "$state/slurmctld.out" 2>&1
slurmd -f "$SLURM_CONF" > "$state/slurmd.out" 2>&1
# Up when the node is idle (seconds here).
for _ in $(seq 1 100); do
  if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix)'; then
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.2
done
echo "slurm did not come up; logs in $state" >&2
sinfo >&2 || true
exit 1
