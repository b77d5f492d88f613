# Shared by tools/run and tools/test: install what is missing, configure, build.
# Sourced, not executed. Expects $root (the checkout).

# Every Debian package the build, the tests and the runs need. Keep this list honest: CI starts
# from a clean Debian 12 machine and has only what this installs.
BLOCKFLOW_PACKAGES=(
  cmake make g++            # toolchain
  libeigen3-dev             # linear algebra (also the matrix exponential in tests)
  nlohmann-json3-dev        # diagram files
  libspdlog-dev             # logging
  libcli11-dev              # command-line parsing
  libgtest-dev              # tests
  gnuplot-nox               # the scopes' plots (PNG through pngcairo, SVG); runs work without it
  libbenchmark-dev          # benchmarks (bench/, built in Release builds; run by tools/bench)
)

blockflow_say() { printf 'blockflow: %s\n' "$*" >&2; }

ensure_packages() {
  local missing=() p
  for p in "${BLOCKFLOW_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
      missing+=("$p")
    fi
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  blockflow_say "installing ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then sudo=(sudo); else
      blockflow_say "need root to install: ${missing[*]} (run as root, or install sudo)"; return 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  if ! "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/blockflow-apt.log 2>&1; then
    "${sudo[@]}" apt-get update -qq >>/tmp/blockflow-apt.log 2>&1 || true
    if ! "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >>/tmp/blockflow-apt.log 2>&1; then
      tail -n 20 /tmp/blockflow-apt.log >&2
      blockflow_say "apt-get could not install ${missing[*]} (log: /tmp/blockflow-apt.log)"
      return 1
    fi
  fi
}

# configure_build DIR [cmake args...]: configure DIR (Release) once. CC/CXX from the caller.
configure_build() {
  local dir=$1; shift
  if [ ! -f "$dir/CMakeCache.txt" ]; then
    mkdir -p "$dir"
    blockflow_say "configuring $dir"
    cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >"$dir/configure.log" 2>&1 || {
      cat "$dir/configure.log" >&2; blockflow_say "cmake failed (log: $dir/configure.log)"; return 1; }
  fi
}

# build_targets DIR [targets...]: incremental build; quiet unless it fails.
build_targets() {
  local dir=$1; shift
  local args=()
  for t in "$@"; do args+=(--target "$t"); done
  if ! cmake --build "$dir" -j2 "${args[@]}" >"$dir/build.log" 2>&1; then
    grep -E 'error|Error' -A3 "$dir/build.log" | head -n 60 >&2
    blockflow_say "build failed (log: $dir/build.log)"
    return 1
  fi
}
