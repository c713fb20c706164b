#!/bin/sh
# A run never replaces the RNet and graph that another run in the same --out trains with:
# starts PROGRAM (tiny preset, seed 0, 200 epochs), waits for its first checkpoint, then asks
# for the stages of seed 1 in the same directory and expects a refusal that names it, with the
# first run's files unchanged.
#   sh concurrent_stages.sh PROGRAM WORK
set -u
program=$1
work=$2
. "$(dirname "$0")/start_until_checkpoint.sh"
start_until_checkpoint "$program" "$work" --seed 0
before=$(cksum "$work/rnet.bin" "$work/graph.bin" 2>/dev/null)
err=$("$program" --preset tiny --seed 1 --stop-after graph --out "$work" 2>&1 >/dev/null)
rc=$?
after=$(cksum "$work/rnet.bin" "$work/graph.bin" 2>/dev/null)
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
[ -n "$before" ] || { echo "the first run wrote no stages"; exit 1; }
[ $rc -ne 0 ] || { echo "the second run was not refused"; exit 1; }
echo "$err" | grep -q "another run is using the RNet and graph files here" ||
  { echo "unexpected message: $err"; exit 1; }
[ "$before" = "$after" ] || { echo "the first run's RNet or graph changed"; exit 1; }
echo "refused, the first run's files unchanged"
