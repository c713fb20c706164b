#!/bin/sh
# Starts (or stops) a one-node SLURM cluster on this machine, as root: munged, slurmctld and
# slurmd, for the sweep tests. Usage: slurm_cluster.sh start|stop
set -eu
host=$(hostname -s)
conf=/etc/slurm/slurm.conf
stop_daemons() {
  for d in slurmd slurmctld munged; do pkill -x $d 2>/dev/null || true; done
  for _ in $(seq 1 20); do
    pgrep -x slurmd >/dev/null || pgrep -x slurmctld >/dev/null || pgrep -x munged >/dev/null ||
      return 0
    sleep 0.5
  done
  # A slurmd sleeping in its registration back-off does not always stop at SIGTERM.
  for d in slurmd slurmctld munged; do pkill -9 -x $d 2>/dev/null || true; done
  sleep 1
}
case "${1:-}" in
start)
  stop_daemons  # a fresh start: a slurmd left from before would not register again soon
  mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge
  # The controller and the node are this host, by name.
  getent hosts "$host" >/dev/null || echo "127.0.0.1 $host" >> /etc/hosts
  if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null
  fi
  chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  chmod 0400 /etc/munge/munge.key
  cpus=$(nproc)
  mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
  cat > "$conf" <<CONF
ClusterName=gofresh
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SchedulerParameters=defer_batch=0
MinJobAge=30
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  # The daemons' own output goes to their logs, not to this script's caller.
  runuser -u munge -- /usr/sbin/munged --force > /dev/null 2>&1 < /dev/null ||
    /usr/sbin/munged --force > /dev/null 2>&1 < /dev/null
  /usr/sbin/slurmctld > /dev/null 2>&1 < /dev/null
  /usr/sbin/slurmd > /dev/null 2>&1 < /dev/null
  for _ in $(seq 1 60); do
    # Up when a job runs on it.
    if sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' &&
       timeout 60 srun -n 1 -t 1 true 2>/dev/null; then
      echo "slurm: node $host up ($(sinfo -h -o '%T %c CPUs'))"
      exit 0
    fi
    sleep 1
  done
  echo "slurm: the node did not come up" >&2
  tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
  exit 1
  ;;
stop)
  stop_daemons
  ;;
*)
  echo "usage: $0 start|stop" >&2
  exit 2
  ;;
esac
