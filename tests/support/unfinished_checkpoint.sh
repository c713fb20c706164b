#!/bin/sh
# An evaluation of an unfinished policy says so: starts PROGRAM (tiny preset, 200 epochs),
# kills it once its first checkpoint exists, evaluates the checkpoint with --eval-only, and
# expects a warning and "complete": false with the epochs it had trained.
#   sh unfinished_checkpoint.sh PROGRAM WORK
set -u
program=$1
work=$2
. "$(dirname "$0")/start_until_checkpoint.sh"
start_until_checkpoint "$program" "$work" --seed 3
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
[ -f "$work/gofresh/checkpoint.bin" ] || { echo "no checkpoint was written"; exit 1; }
err=$("$program" --preset tiny --seed 3 --epochs 200 --out "$work" --eval-only 2>&1 >/dev/null) ||
  { echo "the evaluation failed: $err"; exit 1; }
echo "$err" | grep -q "warning: .*unfinished policy" || { echo "no warning: $err"; exit 1; }
result="$work/gofresh/eval-none-and-graph-X30-gain2-r3.json"
grep -q '"complete": false' "$result" || { echo "not marked incomplete"; exit 1; }
grep -q '"epochs_trained": ' "$result" || { echo "no epochs_trained"; exit 1; }
echo "evaluated with a warning, marked incomplete"
