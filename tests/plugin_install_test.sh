#!/bin/sh
# plugin_install_test.sh CMAKE BUILD_DIR SOURCE_DIR
# Installs the built blockflow into a temporary prefix, builds examples/plugin/ against that
# prefix only (a separate CMake project, as a user would), runs its diagram with the installed
# CLI and compares the friction wheel's outputs with the closed-form answer.
set -eu
cmake=$1 build=$(cd "$2" && pwd) src=$(cd "$3" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/blockflow_install_test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The prefix is where docs/plugins.md installs to, $HOME/opt/blockflow, with HOME=$work, so that
# the guide's commands run below exactly as written.
export HOME="$work"
prefix="$HOME/opt/blockflow"
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" 2>&1 || { cat "$work/install.log"; fail "install"; }
for f in bin/blockflow include/blockflow/plugin_api.h include/blockflow/version.h \
         lib/cmake/blockflow/blockflowConfig.cmake lib/cmake/blockflow/blockflowConfigVersion.cmake \
         share/blockflow/examples/plugin/CMakeLists.txt share/blockflow/examples/plugin/wheel.json; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
# The installed CLI must use the installed libblockflow (RPATH), not the build tree's.
for lib in libblockflow.so libblockflow_blocks.so; do
  ldd "$prefix/bin/blockflow" | grep -q "$lib[^ ]* => $prefix/" ||
    { ldd "$prefix/bin/blockflow"; fail "installed blockflow does not load the $lib under $prefix"; }
done

# A copy of the installed example (as a user without the sources has it), so that its build/
# lands where its diagram says ("build/libmechanics.so").
cp -R "$prefix/share/blockflow/examples/plugin" "$work/example"
rm -rf "$work/example/build"
"$cmake" -S "$work/example" -B "$work/example/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; fail "configure example"; }
"$cmake" --build "$work/example/build" >"$work/build.log" 2>&1 || { cat "$work/build.log"; fail "build example"; }

# Run from another folder: the diagram's plugin path is relative to the diagram, not to here.
cd "$work"
"$prefix/bin/blockflow" run example/wheel.json --out "$work/out" -q || fail "run"
csv="$work/out/log.csv"
[ "$(head -n 1 "$csv")" = "t,u,omega,theta,friction" ] || fail "header: $(head -n 1 "$csv")"

# Closed form (derived in wheel.json's description): J = 0.01, b = 0.1, tau_c = 0.5; before
# t = 1 the 0.3 N m is held by static friction; from t = 1, s = t - 1, A = 15, T = 0.1:
#   omega = A (1 - e^(-s/T)), theta = A (s - T (1 - e^(-s/T))), friction = 0.5 + 0.1 omega
# e.g. t = 1.1: omega = 9.4818083, theta = 0.5518192, friction = 1.4481808
#      t = 1.9: omega = 14.9981491, theta = 12.0001851, friction = 1.9998149
awk -F, 'NR > 1 {
  t = $1 + 0; s = t - 1
  if (t < 1 - 1e-9) { u = 0.3; w = 0; th = 0; f = 0.3 }
  else { u = 2; w = 15 * (1 - exp(-s / 0.1)); th = 15 * (s - 0.1 * (1 - exp(-s / 0.1))); f = 0.5 + 0.1 * w }
  d = 0
  if ((x = $2 - u) * x > 1e-18) d = 1
  if ((x = $3 - w) * x > 1e-12) d = 1
  if ((x = $4 - th) * x > 1e-12) d = 1
  if ((x = $5 - f) * x > 1e-12) d = 1
  if (d) { printf "t = %s: got u %s omega %s theta %s friction %s; expected %.9g %.9g %.9g %.9g\n", $1, $2, $3, $4, $5, u, w, th, f; bad = 1 }
  rows++
}
END { if (rows != 20) { printf "expected 20 rows (t = 0, 0.1, ..., 1.9), got %d\n", rows; bad = 1 } exit bad }' "$csv" ||
  fail "the friction wheel does not follow the closed form"

# Compiled mode from the installed blockflow (docs/compiled.md): the generated code needs no
# header of the source tree, the plugin's blocks run through their interface, the trace is the
# same to the byte.
"$prefix/bin/blockflow" run example/wheel.json --set simulation.compiled=true --out "$work/out_compiled" -q ||
  fail "compiled run"
cmp "$csv" "$work/out_compiled/log.csv" || fail "compiled mode changed the wheel's trace"

# docs/plugins.md, "Write your first block", steps 1-4, word for word in an empty folder: every
# ```sh block in order (one shell, so `cd` carries over); the last one is expected to fail with
# the error block the guide shows, and the run must write the CSV the guide shows.
doc="$src/docs/plugins.md"
cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }
# run_guide NAME START END MIN: the ```sh blocks of docs/plugins.md from the line matching START
# to the next matching END, in order, in one shell in the empty folder $work/NAME/run (so `cd`
# carries over), with the installed blockflow first on PATH; the last block must fail, its
# output in $work/NAME.out. At least MIN blocks.
run_guide() {
  name=$1 dir="$work/$1"
  mkdir -p "$dir/run"
  awk -v dir="$dir" -v start="$2" -v end="$3" '$0 ~ start { on = 1; next } on && $0 ~ end { on = 0 }
    on && /^```sh$/ { inb = 1; n++; next } inb && /^```$/ { inb = 0; next }
    inb { print > (dir "/block" n ".sh") }
    END { print n + 0 > (dir "/blocks") }' "$doc"
  n=$(cat "$dir/blocks")
  [ "$n" -ge "$4" ] || fail "docs/plugins.md: expected at least $4 sh blocks in $name, found $n"
  : >"$dir.sh"
  i=1
  while [ "$i" -lt "$n" ]; do cat "$dir/block$i.sh" >>"$dir.sh"; i=$((i + 1)); done
  echo "sh '$dir/block$n.sh' >'$dir.out' 2>&1 && exit 1; true" >>"$dir.sh"
  # CXXFLAGS: the plugins are compiled as blockflow was (empty in Release). A plugin that frees
  # an Eigen vector the engine allocated must agree with it on Eigen's allocator, which the
  # sanitizers change (plugins.md, "Entry point, compatibility, loading").
  (cd "$dir/run" && CXXFLAGS="$(cache_value CMAKE_CXX_FLAGS)" PATH="$prefix/bin:$PATH" sh -e "$dir.sh") >"$dir.log" 2>&1 ||
    { cat "$dir.log"; fail "docs/plugins.md: $name does not run as written"; }
}
run_guide guide '^### 1\\.' '^## Where blockflow looks' 4
# the documented outputs: the ``` block that starts with "t,u,y" and the one with "error[param.value]"
awk '/^```$/ { if (inb) { inb = 0; exit } } inb { print } /^t,u,y$/ && prev == "```" { inb = 1; print } { prev = $0 }' "$doc" >"$work/doc.csv"
[ -s "$work/doc.csv" ] || fail "docs/plugins.md: no CSV block starting with t,u,y"
cmp -s "$work/doc.csv" "$work/guide/run/myblocks/out/dz/log.csv" ||
  { diff "$work/doc.csv" "$work/guide/run/myblocks/out/dz/log.csv"; fail "docs/plugins.md: the CSV differs from the run's"; }
awk '/^```$/ { if (inb) { inb = 0; exit } } inb { print } /^error\[param.value\]/ && prev == "```" { inb = 1; print } { prev = $0 }' "$doc" >"$work/doc.err"
[ -s "$work/doc.err" ] || fail "docs/plugins.md: no error block"
cmp -s "$work/doc.err" "$work/guide.out" || { diff "$work/doc.err" "$work/guide.out"; fail "docs/plugins.md: the error output differs"; }

# docs/plugins.md, "Second example: blocks with state", word for word in another empty folder:
# its sh blocks in order, the last expected to fail with the two errors the guide shows; the run
# must write the CSV the guide shows (the discrete low-pass exact, the rk4 lag to its digits).
run_guide second '^## Second example' '^## ' 3
csv2=$(find "$work/second/run" -path '*/out/filters/log.csv' | head -n 1)
[ -n "$csv2" ] || { cat "$work/second.log"; fail "docs/plugins.md: the second example wrote no out/filters/log.csv"; }
awk '/^```$/ { if (inb) { inb = 0; exit } } inb { print } /^t,lp\[0\]/ && prev == "```" { inb = 1; print } { prev = $0 }' "$doc" >"$work/second.csv"
[ -s "$work/second.csv" ] || fail "docs/plugins.md: no CSV block starting with t,lp[0]"
cmp -s "$work/second.csv" "$csv2" || { diff "$work/second.csv" "$csv2"; fail "docs/plugins.md: the second example's CSV differs from the run's"; }
awk '/^```$/ { if (inb) { inb = 0; exit } } inb { print } /^error\[param.value\] \/blocks\/1\/params\/offset/ && prev == "```" { inb = 1; print } { prev = $0 }' "$doc" >"$work/second.err"
[ -s "$work/second.err" ] || fail "docs/plugins.md: no error block in the second example"
cmp -s "$work/second.err" "$work/second.out" || { diff "$work/second.err" "$work/second.out"; fail "docs/plugins.md: the second example's errors differ"; }

# docs/plugins.md, "Embedding the engine": its embed.cpp and CMakeLists.txt, built against the
# prefix, run on a diagram of built-in blocks only: 2 integrated from 0 is 2 t, exactly with
# rk4; the scope's last row is at t = 1.5 (none at t_end).
mkdir "$work/embed"
awk -v dir="$work/embed" '/^## Embedding the engine/ { on = 1 } on && /^```cpp$/ { f = dir "/embed.cpp"; next }
  on && /^```cmake$/ { f = dir "/CMakeLists.txt"; next } f != "" && /^```$/ { close(f); f = ""; next }
  f != "" { print > f }' "$doc"
[ -s "$work/embed/embed.cpp" ] && [ -s "$work/embed/CMakeLists.txt" ] || fail "docs/plugins.md: no embed.cpp or CMakeLists.txt block"
# A program links libblockflow itself, so it takes the flags blockflow was built with (the
# sanitizer build's -fsanitize: its runtime must come first in a program, not in a library).
"$cmake" -S "$work/embed" -B "$work/embed/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_CXX_FLAGS="$(cache_value CMAKE_CXX_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(cache_value CMAKE_EXE_LINKER_FLAGS)" \
  >"$work/embed.log" 2>&1 && "$cmake" --build "$work/embed/build" >>"$work/embed.log" 2>&1 ||
  { cat "$work/embed.log"; fail "docs/plugins.md: the embedding example does not build"; }
cat >"$work/embed/ramp.json" <<'JSON'
{"blockflow": 1, "name": "ramp", "simulation": {"t_end": 2, "solver": "rk4", "max_step": 0.1},
 "blocks": [{"id": "c", "type": "constant", "params": {"value": 2}}, {"id": "i", "type": "integrator"},
            {"id": "log", "type": "scope", "params": {"period": 0.5}}],
 "connections": [{"from": "c.y", "to": "i.u"}, {"from": "i.y", "to": "log.u1"}]}
JSON
out=$("$work/embed/build/embed" "$work/embed/ramp.json") || fail "embed ramp.json"
[ "$out" = "log at t = 1.5: i.y = 3" ] || fail "embed printed: $out"
"$work/embed/build/embed" "$work/example/wheel.json" 2>"$work/embed.err" && fail "embed ran a diagram of plugin blocks without the plugin"
grep -q "error\[block.unknown_type\]" "$work/embed.err" || { cat "$work/embed.err"; fail "embed: no error for the plugin's block type"; }

echo "docs/plugins.md steps 1-4 ran as written; CSV and error output as documented"
echo "docs/plugins.md second example (lowpass, lag) ran as written; CSV and errors as documented"
echo "docs/plugins.md embedding example built and ran: $out"
echo "installed, built examples/plugin against $prefix, ran wheel.json: 20 rows match the closed form"
