#!/usr/bin/env bash
# bench/compare_layouts.sh [-r ROUNDS] [-f FILTER] [-o DIR] OLD [NEW]
#
# Compares two versions of the engine library (libblockflow) the way docs/performance.md
# ("Code layout, and how changes are compared") describes: each built in four code layouts
# (default, -falign-functions=32, -falign-functions=64, -falign-loops=64), run by its own
# version's benchmark program and blocks library (built once per version in the default
# layout: for a change inside the engine they are the same code, and their sources lie in
# folders of one name length, so the same bytes), the eight alternately, ROUNDS times (default
# 2), 3 repetitions each; prints every median and, per version, the median over layouts and
# rounds. A change to the engine is worth keeping when NEW is faster in that median and slower
# in no layout in every round; differences of 2 or 3 % in the median are within what two
# builds of the same code show (docs/performance.md).
#
#   OLD, NEW   git revisions (commit, branch, tag) of this repository; NEW may be "." for the
#              working tree as it is, the default.
#   -f FILTER  Google Benchmark filter (default: the engine side of (a) and (b),
#              '^(open_loop|direct)/engine$')
#   -o DIR     where the sources, builds and copies go (default: build-layouts/ here; reused:
#              a second comparison rebuilds only what changed)
#
# Example: bench/compare_layouts.sh HEAD        # the working tree's changes against HEAD
# Needs the packages tools/bench installs; takes some 6 minutes to build on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/tools/lib/common.sh"

rounds=2
filter='^(open_loop|direct)/engine$'
work="$root/build-layouts"
while getopts 'r:f:o:' opt; do
  case $opt in
    r) rounds=$OPTARG ;;
    f) filter=$OPTARG ;;
    o) work=$OPTARG ;;
    *) sed -n '2,20p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
if [ $# -lt 1 ] || [ $# -gt 2 ]; then sed -n '2,20p' "$0" >&2; exit 2; fi
if ! [[ "$rounds" =~ ^[1-9][0-9]*$ ]]; then blockflow_say "-r takes a whole number >= 1, got '$rounds'"; exit 2; fi
old_rev=$1
new_rev=${2:-.}
for rev in "$old_rev" "$new_rev"; do
  if [ "$rev" != "." ] && ! git -C "$root" rev-parse --verify --quiet "$rev^{commit}" >/dev/null; then
    blockflow_say "'$rev' is not a revision of this repository"; exit 2
  fi
done
ensure_packages
mkdir -p "$work"
work="$(cd "$work" && pwd)"

# A revision's files in $work/src-<name> (the working tree: its tracked and untracked files as
# they are, without the build folders).
export_source() {
  local rev=$1 dest=$2
  rm -rf "$dest.new"
  mkdir -p "$dest.new"
  if [ "$rev" = "." ]; then
    (cd "$root" && git ls-files -z --cached --others --exclude-standard |
      while IFS= read -r -d '' f; do [ -e "$f" ] && printf '%s\0' "$f"; done |
      tar --null -T - -cf - | tar -xf - -C "$dest.new")
  else
    git -C "$root" archive "$rev" | tar -x -C "$dest.new"
  fi
  # Keep the old copy (and so the builds' timestamps) when nothing changed.
  if [ -d "$dest" ] && diff -rq "$dest" "$dest.new" >/dev/null 2>&1; then rm -rf "$dest.new"; return; fi
  rm -rf "$dest"
  mv "$dest.new" "$dest"
}
export_source "$old_rev" "$work/src-a"
export_source "$new_rev" "$work/src-b"

layouts=("" "-falign-functions=32" "-falign-functions=64" "-falign-loops=64")
build_engine() {  # src-name layout-index [extra targets...]
  local name=$1 i=$2 b="$work/build-$1-$2"
  shift 2
  if [ ! -f "$b/CMakeCache.txt" ]; then
    cmake -S "$work/src-$name" -B "$b" -DCMAKE_BUILD_TYPE=Release -DBLOCKFLOW_BUILD_BENCH=ON \
      -DCMAKE_CXX_FLAGS="${layouts[$i]}" >"$b.configure.log" 2>&1 || { cat "$b.configure.log" >&2; exit 1; }
  fi
  cmake --build "$b" -j2 --target blockflow_engine "$@" >"$b.build.log" 2>&1 || { tail -n 30 "$b.build.log" >&2; exit 1; }
}
soname() { objdump -p "$1" | awk '$1 == "SONAME" { print $2 }'; }
# One folder per version and layout, all names of one length (the environment's size is part of
# a process's layout too): that version's benchmark program and blocks library, and its engine
# library in that layout.
for name in a b; do
  rev=$([ $name = a ] && echo "$old_rev" || echo "$new_rev")
  blockflow_say "building $rev: the benchmark program, the blocks library and libblockflow (default layout)"
  build_engine $name 0 blockflow_blocks blockflow_bench
  common="$work/build-$name-0"
  [ -x "$common/bench/blockflow_bench" ] || { blockflow_say "no benchmark program was built (is libbenchmark-dev installed?)"; exit 1; }
  for i in 0 1 2 3; do
    if [ "$i" -gt 0 ]; then
      blockflow_say "building libblockflow of $rev in layout $i (${layouts[$i]})"
      build_engine $name $i
    fi
    d="$work/run-$name$i"
    mkdir -p "$d"
    cp -f "$common/bench/blockflow_bench" "$d/blockflow_bench"
    cp -fL "$common/libblockflow_blocks.so" "$d/$(soname "$common/libblockflow_blocks.so")"
    cp -fL "$work/build-$name-$i/libblockflow.so" "$d/$(soname "$work/build-$name-$i/libblockflow.so")"
  done
done

results="$work/results.txt"
: >"$results"
blockflow_say "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
printf 'old = %s, new = %s; medians of 3 repetitions, CPU time in each benchmark'"'"'s unit (ms for (a) and (b))\n' "$old_rev" "$new_rev"
for r in $(seq 1 "$rounds"); do
  for i in 0 1 2 3; do
    for name in a b; do
      d="$work/run-$name$i"
      LD_LIBRARY_PATH="$d" "$d/blockflow_bench" --benchmark_filter="$filter" --benchmark_repetitions=3 \
        --benchmark_display_aggregates_only=true --benchmark_format=json 2>/dev/null |
        awk -v name="$name" -v layout="$i" -v round="$r" '
          /"name": / { n = $2; gsub(/[",]/, "", n); sub(/_median$/, "", n) }
          /"aggregate_name": "median"/ { median = 1 }
          /"cpu_time": / && median { t = $2; gsub(/,/, "", t); print round, layout, name, n, t; median = 0 }' >>"$results"
    done
  done
done
if [ ! -s "$results" ]; then blockflow_say "no benchmark matched the filter '$filter'"; exit 2; fi
# The table: one line per benchmark, layout and round; then the medians over layouts and rounds.
awk -v old="$old_rev" -v new="$new_rev" -v layouts="default|-falign-functions=32|-falign-functions=64|-falign-loops=64" '
  BEGIN { split(layouts, L, "|") }
  { key = $4 SUBSEP $1 SUBSEP $2; v[key, $3] = $5; bench[$4] = 1; all[$4, $3] = all[$4, $3] " " $5; rows[key] = 1 }
  function median(list,   a, n, i, j, x) {
    n = split(list, a, " ")
    for (i = 2; i <= n; i++) { x = a[i]; for (j = i - 1; j >= 1 && a[j] > x; j--) a[j + 1] = a[j]; a[j + 1] = x }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  END {
    for (b in bench) {
      printf "\n%s\n  %-6s %-22s %12s %12s\n", b, "round", "layout", "old", "new"
      for (r = 1; r <= 100; r++) for (i = 0; i < 4; i++) {
        k = b SUBSEP r SUBSEP i
        if (k in rows) printf "  %-6d %-22s %12.3g %12.3g\n", r, L[i + 1], v[k, "a"], v[k, "b"]
      }
      printf "  median over layouts and rounds: old %.3g, new %.3g\n", median(all[b, "a"]), median(all[b, "b"])
    }
  }' "$results"
