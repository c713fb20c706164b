#!/usr/bin/env bash
# Runs Google Benchmark programs on an idle machine and beside 1 and 2 competing busy processes
# (plain busy loops, nice 0 unless NICE is set), one after the other in one run, and prints one
# table row per benchmark and load. Each program is "path [args...]" in one string, e.g.
#
#   benchmarks/under_load.sh "build/benchmarks/sac_bench --benchmark_filter=BM_SACUpdate/"
#   benchmarks/under_load.sh "build/benchmarks/rnet_bench --benchmark_filter=Train" \
#                            "/usr/bin/python3 benchmarks/torch_sac_bench.py"
#
# A program that is not a Google Benchmark binary must print lines "name ... value unit/s".
# MIN_TIME (seconds per benchmark, default 20: the thread pool's load adaptation probes its
# first choice after 2 s and settles within about 15) and LOADS (default "0 1 2") adjust the run.
set -euo pipefail

min_time=${MIN_TIME:-20}
loads=${LOADS:-"0 1 2"}
nice_level=${NICE:-0}
pids=()
stop_load() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  pids=()
}
trap stop_load EXIT

printf '| load | program | benchmark | result |\n|---|---|---|---|\n'
for load in $loads; do
  for ((k = 0; k < load; ++k)); do
    nice -n "$nice_level" bash -c 'while :; do :; done' &
    pids+=($!)
  done
  sleep 1
  for program in "$@"; do
    read -r -a cmd <<<"$program"
    if [[ "$("${cmd[0]}" --help 2>&1 || true)" == *benchmark_filter* ]]; then
      "${cmd[@]}" --benchmark_min_time="$min_time" --benchmark_format=console 2>/dev/null |
        awk -v load="$load" -v prog="$(basename "${cmd[0]}")" '
          /^BM_/ { rate = ""; mode = "";
                   for (i = 1; i <= NF; ++i) {
                     if ($i ~ /(\/s|per_second)=/) rate = $i;
                     if ($i == "workers=0") mode = " (ended on the caller alone)";
                   }
                   printf "| %s | %s | %s | %s%s |\n", load, prog, $1, rate, mode }'
    else
      "${cmd[@]}" | awk -v load="$load" -v prog="$(basename "${cmd[-1]}")" \
        'NF >= 3 { name = $1; for (i = 2; i <= NF - 2; ++i) name = name " " $i;
                   printf "| %s | %s | %s | %s %s |\n", load, prog, name, $(NF-1), $NF }'
    fi
  done
  stop_load
done
