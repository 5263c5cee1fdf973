#!/bin/sh
# A private one-node Slurm cluster on this machine (as root), to run what
# bench/distributed/slurm_reference.py writes for real: Debian's slurmctld, slurmd,
# slurm-client and munge. Not part of CTest (it starts daemons); how the Slurm path was
# checked end to end:
#   sh tests/distributed/slurm_local_cluster.sh start
#   export SLURM_CONF=/tmp/rg-slurm/slurm.conf
#   python3 bench/distributed/slurm_reference.py scenes/cornell-box --spp 1024 --width 64 \
#     --height 64 --parts 4 --rastergi "$PWD/build/rastergi" -o /tmp/rg-slurm-ref
#   sbatch --test-only /tmp/rg-slurm-ref/parts.sbatch && sh /tmp/rg-slurm-ref/submit.sh
#   ... then compare its EXRs with a single run's; sh tests/distributed/slurm_local_cluster.sh stop
set -eu
dir=/tmp/rg-slurm
case "${1:-}" in
start)
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  host=$(hostname)
  cat > "$dir/slurm.conf" <<CONF
ClusterName=rg
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=cpu Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  pgrep -x munged >/dev/null || /usr/sbin/munged --force
  slurmctld -f "$dir/slurm.conf"
  sleep 2
  slurmd -f "$dir/slurm.conf"
  sleep 3
  SLURM_CONF="$dir/slurm.conf" sinfo
  ;;
stop)
  [ -f "$dir/slurmd.pid" ] && kill "$(cat "$dir/slurmd.pid")" || true
  [ -f "$dir/slurmctld.pid" ] && kill "$(cat "$dir/slurmctld.pid")" || true
  ;;
*)
  echo "usage: $0 start|stop" >&2
  exit 2
  ;;
esac
