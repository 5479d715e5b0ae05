#!/usr/bin/env bash
# Starts a single-node Slurm cluster on loopback for tests/it/slurm.rs (Debian bookworm: slurm-wlm
# 22.05 and munge from apt). Idempotent: when `sinfo` already shows the node idle it does nothing.
# Runs as root (uses sudo otherwise). No systemd needed: the daemons are started directly.
#
#   .ci/slurm-setup.sh          # exit 0 once the node "localhost" is idle in partition "debug"
#
# Config: /etc/slurm/slurm.conf (written only when it is absent or was written by this script),
# state under /var/spool/slurm-lustre, logs under /var/log/slurm-lustre.
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

node_idle() {
  sinfo -h -N -n localhost -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'
}

if command -v sinfo >/dev/null 2>&1 && node_idle; then
  echo "slurm-setup: node localhost already up"
  exit 0
fi

if ! command -v slurmctld >/dev/null 2>&1 || ! command -v munged >/dev/null 2>&1; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq slurm-wlm munge >/dev/null
fi

# munge: a key readable only by the munge user, its run and log folders, then the daemon.
$SUDO install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
$SUDO install -d -o munge -g munge -m 0755 /run/munge
if ! $SUDO test -s /etc/munge/munge.key; then
  $SUDO dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
fi
$SUDO chown munge:munge /etc/munge/munge.key
$SUDO chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  $SUDO runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 50); do
    munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
    sleep 0.1
  done
fi
munge -n | unmunge >/dev/null

# slurm.conf from what slurmd detects on this machine (CPUs, sockets, cores, memory), so the
# node is not drained for a hardware mismatch. The node is called "localhost" (slurmd -N).
CONF=/etc/slurm/slurm.conf
MARK="# written by lustre .ci/slurm-setup.sh"
if [ ! -f "$CONF" ] || grep -qF "$MARK" "$CONF"; then
  HW=$(slurmd -C | head -1 | sed -e 's/^NodeName=[^ ]* //')
  # Leave a little memory to the system; Slurm drains a node whose memory is below RealMemory.
  MEM=$(echo "$HW" | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
  HW=$(echo "$HW" | sed -e "s/RealMemory=[0-9]*/RealMemory=$((MEM * 9 / 10))/")
  $SUDO install -d /etc/slurm
  $SUDO tee "$CONF" >/dev/null <<EOF
$MARK
ClusterName=lustre-ci
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=/var/spool/slurm-lustre/ctld
SlurmdSpoolDir=/var/spool/slurm-lustre/d
SlurmctldPidFile=/run/slurmctld-lustre.pid
SlurmdPidFile=/run/slurmd-lustre.pid
SlurmctldLogFile=/var/log/slurm-lustre/slurmctld.log
SlurmdLogFile=/var/log/slurm-lustre/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=60
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 $HW State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
fi
$SUDO install -d -m 0755 /var/spool/slurm-lustre/ctld /var/spool/slurm-lustre/d /var/log/slurm-lustre

# The daemons (not started twice: a leftover from an earlier run keeps serving).
if ! scontrol ping 2>/dev/null | grep -q 'is UP'; then
  $SUDO /usr/sbin/slurmctld -c    # -c: start clean, without state from an earlier cluster
fi
if ! pgrep -f '^/usr/sbin/slurmd -N localhost' >/dev/null 2>&1; then
  $SUDO /usr/sbin/slurmd -N localhost
fi

for _ in $(seq 60); do
  if node_idle; then
    sinfo
    echo "slurm-setup: node localhost is up"
    exit 0
  fi
  # A node left DOWN or DRAINED by an earlier cluster comes back once resumed.
  if sinfo -h -N -n localhost -o '%T' 2>/dev/null | grep -qE 'down|drain'; then
    $SUDO scontrol update NodeName=localhost State=RESUME 2>/dev/null || true
  fi
  sleep 1
done
echo "slurm-setup: the node did not come up; logs:" >&2
tail -n 20 /var/log/slurm-lustre/slurmctld.log /var/log/slurm-lustre/slurmd.log >&2 || true
sinfo >&2 || true
exit 1
