#!/bin/sh
# bench/peak_memory.sh BLOCKFLOW PEAK_RSS DIAGRAM MAX_STEP STEPS_SMALL STEPS_LARGE [MAX_GROWTH_KB]
#
# Runs `BLOCKFLOW run DIAGRAM` for STEPS_SMALL and then STEPS_LARGE integration steps
# (t_end = steps * MAX_STEP, MAX_STEP being the diagram's fixed step), each in its own process,
# writing its CSV files to a temporary folder, and prints the peak resident memory of each
# (PEAK_RSS is blockflow_peak_rss). Scopes stream their rows to disk through a bounded buffer, so
# the longer run must not need more memory: fails when its peak exceeds the shorter one's by more
# than MAX_GROWTH_KB (default 1024 kB, less than the rows of 1e6 steps of
# dc_motor_open_loop.json would take in memory: 1e5 rows of 3 doubles, 2.4 MB).
set -eu
[ $# -ge 6 ] || { echo "usage: $0 BLOCKFLOW PEAK_RSS DIAGRAM MAX_STEP STEPS_SMALL STEPS_LARGE [MAX_GROWTH_KB]" >&2; exit 2; }
blockflow=$1 peak_rss=$2 diagram=$3 max_step=$4 small=$5 large=$6 max_growth=${7:-1024}
out=$(mktemp -d "${TMPDIR:-/tmp}/blockflow_peak_memory.XXXXXX")
trap 'rm -rf "$out"' EXIT INT TERM

measure() {  # steps -> peak kB; prints a line to stderr
  t_end=$(awk -v n="$1" -v h="$max_step" 'BEGIN { printf "%.10g", n * h }')
  start=$(date +%s.%N)
  kb=$("$peak_rss" "$blockflow" run "$diagram" --t-end "$t_end" --out "$out/run" -q) ||
    { echo "blockflow run failed for $1 steps" >&2; exit 1; }
  end=$(date +%s.%N)
  rows=$(( $(find "$out/run" -name '*.csv' -exec cat {} + | wc -l) ))
  bytes=$(find "$out/run" -name '*.csv' -exec cat {} + | wc -c)
  awk -v n="$1" -v kb="$kb" -v r="$rows" -v b="$bytes" -v s="$start" -v e="$end" \
    'BEGIN { printf "%12d steps: peak RSS %8d kB  (%d CSV lines, %.1f MB written, %.2f s)\n", n, kb, r, b / 1e6, e - s }' >&2
  rm -rf "$out/run"
  echo "$kb"
}

a=$(measure "$small")
b=$(measure "$large")
growth=$((b - a))
echo "peak RSS growth from $small to $large steps: $growth kB (allowed: $max_growth kB)"
[ "$growth" -le "$max_growth" ] || { echo "FAIL: the peak memory grows with the length of the run" >&2; exit 1; }
