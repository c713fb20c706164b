# Sourced by the shell tests: start_until_checkpoint PROGRAM WORK ARGS... starts PROGRAM (tiny
# preset, 200 epochs, ARGS) into a fresh WORK in the background, sets $pid, and returns once its
# first policy checkpoint exists (or after a minute).
start_until_checkpoint() {
  _program=$1
  _work=$2
  shift 2
  rm -rf "$_work"
  "$_program" --preset tiny --epochs 200 --out "$_work" "$@" >/dev/null 2>&1 &
  pid=$!
  _i=0
  while [ ! -f "$_work/gofresh/checkpoint.bin" ] && [ $_i -lt 600 ]; do
    sleep 0.1
    _i=$((_i + 1))
  done
}
