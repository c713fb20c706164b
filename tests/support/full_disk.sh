#!/bin/sh
# A write that fails (here: a file size limit, as a full disk would) names the file and the
# reason, and leaves no partial artifact: no dataset directory that looks whole, no half-written
# graph, no temporaries. Run again with room, the run reuses what was written whole.
#   sh full_disk.sh GENERATE_DATASET UMAZE WORK
set -u
generate=$1
umaze=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
# SIGXFSZ ignored: the write fails with EFBIG instead of killing the process.
limited() { sh -c "trap '' XFSZ; ulimit -f 64; exec \"\$@\"" sh "$@"; }
err=$(limited "$generate" --env umaze --episodes 50 --out "$work/data" 2>&1) &&
  { echo "generate_dataset did not fail"; exit 1; }
echo "$err" | grep -q "write failed (File too large)" || { echo "unexpected message: $err"; exit 1; }
ls "$work" | grep -q . && { echo "left behind: $(ls "$work")"; exit 1; }
err=$(limited "$umaze" --preset tiny --out "$work/run" 2>&1) && { echo "umaze did not fail"; exit 1; }
echo "$err" | grep -q "graph.bin: write failed (File too large).*the file is unchanged" ||
  { echo "unexpected message: $err"; exit 1; }
[ -e "$work/run/graph.bin" ] && { echo "a graph.bin was left"; exit 1; }
ls -a "$work/run" "$work/run/gofresh" | grep -q "tmp-" && { echo "temporaries were left"; exit 1; }
out=$("$umaze" --preset tiny --out "$work/run" 2>&1) || { echo "the rerun failed: $out"; exit 1; }
echo "$out" | grep -q "rnet epoch" && { echo "the whole RNet was not reused"; exit 1; }
echo "refused with the reason, nothing partial left, the rerun reused the RNet"
