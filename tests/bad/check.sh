#!/bin/sh
# Runs every invalid diagram of tests/bad/manifest.tsv through `blockflow validate` and
# `blockflow run --out DIR`; see tests/bad/README.md.
#   sh tests/bad/check.sh BLOCKFLOW_EXE [--enforced-only] [NAME_SUBSTRING]
# Exit 0 when every "enforce" line passes; "known-bug" lines are reported, never fatal.
set -u
if [ $# -lt 1 ]; then
  echo "usage: $0 BLOCKFLOW_EXE [--enforced-only] [NAME_SUBSTRING]" >&2
  exit 64
fi
EXE=$1
shift
ENFORCED_ONLY=0
FILTER=
for a in "$@"; do
  case $a in
    --enforced-only) ENFORCED_ONLY=1 ;;
    *) FILTER=$a ;;
  esac
done
HERE=$(cd "$(dirname "$0")" && pwd)
MANIFEST=$HERE/manifest.tsv
LIMIT=${BAD_DIAGRAM_TIMEOUT:-20}
[ -x "$EXE" ] || { echo "check.sh: $EXE is not an executable" >&2; exit 64; }
[ -r "$MANIFEST" ] || { echo "check.sh: no $MANIFEST" >&2; exit 64; }

TMP=$(mktemp -d "${TMPDIR:-/tmp}/blockflow-bad.XXXXXX") || exit 70
trap 'rm -rf "$TMP"' EXIT
trap 'exit 130' INT TERM
TAB=$(printf '\t')

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

# nest N OPEN INNER CLOSE: OPEN repeated N times, INNER, CLOSE repeated N times (one line)
nest() {
  awk -v n="$1" -v o="$2" -v m="$3" -v c="$4" 'BEGIN {
    s = ""; t = o; k = n; while (k > 0) { if (k % 2) s = s t; t = t t; k = int(k / 2) }
    printf "%s%s", s, m
    s = ""; t = c; k = n; while (k > 0) { if (k % 2) s = s t; t = t t; k = int(k / 2) }
    printf "%s", s }'
}

# generate NAME FILE: writes the run-time case NAME (manifest "gen:NAME") to FILE
generate() {
  case $1 in
    deep_param|deep_1000)
      n=100000; [ "$1" = deep_1000 ] && n=1000
      { printf '{"blockflow": 1, "simulation": {"t_end": 1},\n "blocks": [{"id": "c", "type": "constant", "params": {"value": '
        nest $n '[' '' ']'; printf '}}]}\n'; } > "$2" ;;
    deep_simulation)
      { printf '{"blockflow": 1, "simulation": {"t_end": '; nest 100000 '[' '' ']'
        printf '},\n "blocks": [{"id": "c", "type": "constant"}]}\n'; } > "$2" ;;
    deep_parameters)
      { printf '{"blockflow": 1, "simulation": {"t_end": 1}, "parameters": {"p": '; nest 100000 '{"a":' '1' '}'
        printf '},\n "blocks": [{"id": "c", "type": "constant"}]}\n'; } > "$2" ;;
    50mb_description)  # 50 MiB of 'x' in the description, and t_end 0
      { printf '{"blockflow": 1, "description": "'
        head -c 52428800 /dev/zero | tr '\000' x
        printf '",\n "simulation": {"t_end": 0},\n "blocks": [{"id": "c", "type": "constant"}]}\n'; } > "$2" ;;
    50mb_blocks)  # 1 400 000 clock blocks, ~50 MB; the limit is 1 000 000 blocks
      awk 'BEGIN { printf "{\"blockflow\": 1, \"simulation\": {\"t_end\": 1},\n\"blocks\": [\n"
                   for (i = 0; i < 1400000; i++) printf "%s{\"id\": \"b%d\", \"type\": \"clock\"}\n", (i ? "," : ""), i
                   printf "]}\n" }' > "$2" ;;
    *) return 1 ;;
  esac
}

# check KIND FILE EXPECTED OUTDIR: runs one command; sets WHY (empty when it passed) and SECS
check() {
  kind=$1 file=$2 expected=$3 outdir=$4
  WHY=
  t0=$(now)
  if [ "$kind" = validate ]; then
    timeout -k 5 "$LIMIT" "$EXE" validate "$file" > "$TMP/stdout" 2> "$TMP/stderr" < /dev/null
  else
    timeout -k 5 "$LIMIT" "$EXE" run "$file" --out "$outdir" -q > "$TMP/stdout" 2> "$TMP/stderr" < /dev/null
  fi
  rc=$?
  SECS=$(elapsed "$t0" "$(now)")
  first=$(sed -n 's/^error\[\([^]]*\)\].*/\1/p' "$TMP/stderr" | head -n 1)
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
    WHY="$kind: timed out after ${LIMIT} s"
  elif [ $rc -gt 128 ]; then
    WHY="$kind: killed by signal $((rc - 128))"
  elif [ $rc -ne 2 ]; then
    WHY="$kind: exit code $rc, expected 2"
  fi
  if grep -q -e 'terminate' -e 'Aborted' -e 'Segmentation' -e 'ERROR: AddressSanitizer' -e 'runtime error:' \
       -e 'LeakSanitizer' -e 'error\[internal\]' "$TMP/stdout" "$TMP/stderr"; then
    WHY="${WHY:+$WHY; }$kind: crash or sanitizer report in the output"
  fi
  if [ -z "$WHY" ]; then
    ok=0
    old_ifs=$IFS; IFS='|'
    for e in $expected; do [ "$first" = "$e" ] && ok=1; done
    IFS=$old_ifs
    [ $ok -eq 1 ] || WHY="$kind: first diagnostic is error[${first:-none}], expected error[$expected]"
  fi
  if [ "$kind" = run ] && [ -e "$outdir" ]; then
    WHY="${WHY:+$WHY; }run: created $outdir"
  fi
  if [ -n "$WHY" ]; then
    sed -n '1,3p' "$TMP/stderr" | cut -c1-300 | sed 's/^/      | /' > "$TMP/excerpt"
  fi
}

pass=0 fail=0 xfail=0 xpass=0 total=0
failed_names=
start=$(now)
while IFS="$TAB" read -r name expected status reason; do
  case $name in ''|'#'*) continue ;; esac
  if [ -n "$FILTER" ]; then case $name in *"$FILTER"*) ;; *) continue ;; esac; fi
  [ "$ENFORCED_ONLY" -eq 1 ] && [ "$status" != enforce ] && continue
  total=$((total + 1))
  case $name in
    gen:*)
      gname=${name#gen:}
      file=$TMP/$gname.json
      if ! generate "$gname" "$file"; then
        echo "FAIL  $name: check.sh cannot generate it"; fail=$((fail + 1)); continue
      fi ;;
    *) file=$HERE/$name ;;
  esac
  if [ ! -f "$file" ]; then
    echo "FAIL  $name: no such file"; fail=$((fail + 1)); failed_names="$failed_names $name"; continue
  fi
  check validate "$file" "$expected" ""
  why=$WHY secs=$SECS
  # A known bug is run once (validate); `run` as well when validate is fine, to tell XPASS.
  if [ -z "$why" ] || [ "$status" = enforce ]; then
    outdir=$TMP/out.$total
    check run "$file" "$expected" "$outdir"
    [ -n "$WHY" ] && why="${why:+$why; }$WHY"
    secs="$secs+$SECS"
    rm -rf "$outdir"
  fi
  case $name in gen:*) rm -f "$file" ;; esac
  if [ "$status" = enforce ]; then
    if [ -z "$why" ]; then
      echo "PASS  $name [$expected] ${secs}s"; pass=$((pass + 1))
    else
      echo "FAIL  $name [$expected] ${secs}s: $why"; cat "$TMP/excerpt"
      fail=$((fail + 1)); failed_names="$failed_names $name"
    fi
  else
    if [ -z "$why" ]; then
      echo "XPASS $name [$expected] ${secs}s: passes now; if the weakness in its reason is fixed, mark it 'enforce'"
      xpass=$((xpass + 1))
    else
      echo "XFAIL $name [$expected] ${secs}s: $why"; cat "$TMP/excerpt"
      xfail=$((xfail + 1))
    fi
  fi
done < "$MANIFEST"

echo "bad diagrams: $total checked, $pass passed, $fail failed, $xfail known bugs (xfail), $xpass xpass, $(elapsed "$start" "$(now)") s"
if [ $fail -gt 0 ]; then
  echo "failed:$failed_names"
  exit 1
fi
[ $total -gt 0 ] || { echo "check.sh: nothing matched" >&2; exit 1; }
exit 0
