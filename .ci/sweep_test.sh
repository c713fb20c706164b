#!/bin/sh
# A tiny sweep through SLURM and locally gives the same results, byte for byte, and a policy
# job stopped with SIGUSR1 mid-run (as SLURM does before a time limit) requeues and resumes to
# the same result. Usage: sweep_test.sh PROGRAM SWEEP_FILE WORK_DIR (a SLURM cluster running).
set -eu
program=$1
sweep=$2
work=$3
rm -rf "$work" && mkdir -p "$work"
"$program" sweep "$sweep" --out "$work/local" --workers 2 > "$work/local.txt" 2>&1 ||
  { tail -n 30 "$work/local.txt"; echo "sweep test: the local sweep failed" >&2; exit 1; }
"$program" sweep "$sweep" --out "$work/slurm" --launcher slurm > "$work/slurm.txt" 2>&1 ||
  { cat "$work/slurm.txt"; echo "sweep test: sbatch failed" >&2; exit 1; }
policy=$(awk '$1 == "policy" {print $2}' "$work/slurm/slurm/submitted.txt")
arrays=$(awk '{print $2}' "$work/slurm/slurm/submitted.txt" | paste -sd, -)
trap 'scancel "$arrays" 2>/dev/null || true' EXIT
# Stop the first policy task once it has trained a few epochs.
first=$(head -n 1 "$work/slurm/slurm/policy.jobs" | cut -d' ' -f1)
metrics=$(grep -o "'runs/[^']*'" "$work/slurm/slurm/policy.jobs" | head -n 1 | tr -d "'")
method=$(head -n 1 "$work/slurm/slurm/policy.jobs" | grep -o "policy.method=[a-z-]*" | cut -d= -f2)
signalled=no
for _ in $(seq 1 1500); do
  if [ -f "$work/slurm/$metrics/$method/metrics.jsonl" ] &&
     [ "$(wc -l < "$work/slurm/$metrics/$method/metrics.jsonl")" -ge 3 ]; then
    # SLURM refuses signals while a task starts up ("try again later").
    if scancel --signal=USR1 --batch "${policy}_0" 2>> "$work/scancel.txt"; then
      signalled=yes
      break
    fi
  fi
  sleep 0.2
done
[ "$signalled" = yes ] || { echo "sweep test: the policy job never ran" >&2; exit 1; }
for _ in $(seq 1 900); do
  [ -z "$(squeue -h -j "$arrays" 2>/dev/null)" ] && break
  # A requeued task waits out a begin time of a minute or two; start it now.
  squeue -h -r -j "$policy" -o '%i %r' 2>/dev/null | awk '$2 == "BeginTime" {print $1}' |
    while read -r task; do scontrol update JobId="$task" StartTime=now 2>/dev/null || true; done
  sleep 1
done
"$program" sweep status "$work/slurm" || { echo "sweep test: the SLURM sweep did not finish" >&2; exit 1; }
grep -q "stopped on request" "$work/slurm/logs/$first.log" ||
  { tail -n 20 "$work/slurm/logs/$first.log"; echo "sweep test: $first was not stopped by SIGUSR1" >&2; exit 1; }
grep -q "resuming from" "$work/slurm/logs/$first.log" ||
  { echo "sweep test: $first did not resume after its requeue" >&2; exit 1; }
cmp "$work/local/table.json" "$work/slurm/table.json" ||
  { echo "sweep test: the SLURM and local sweeps differ" >&2; exit 1; }
echo "sweep test: SLURM and local sweeps agree byte for byte; $first resumed after SIGUSR1"
