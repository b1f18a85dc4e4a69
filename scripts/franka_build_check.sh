#!/usr/bin/env bash
# CI's check of the Franka arm adapter against the real libfranka: builds libfranka 0.9.2 from the
# source archive in ../shared/vendor/ (libfranka is not in Debian), configures a second codex build
# that finds it, and compiles and links codex-run-policy with the arm enabled, warnings as errors.
# Skipped, saying so, when the archive is not there. Users install libfranka their own way
# (examples/franka_leap/README.md); this script is for CI.
set -euo pipefail
cd "$(dirname "$0")/.."
archive=../shared/vendor/libfranka-0.9.2.tar.gz
if [ ! -f "$archive" ]; then
  echo "codex: $archive not found: the libfranka build check is skipped"
  exit 0
fi
bash scripts/install_deps.sh
if ! dpkg-query -W -f='${Status}' libpoco-dev 2>/dev/null | grep -q "install ok installed"; then
  as_root=()
  [ "$(id -u)" -eq 0 ] || as_root=(sudo)
  "${as_root[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends libpoco-dev
fi
jobs=$(nproc)
root="$PWD/build-franka"
if [ ! -f "$root/prefix/lib/cmake/Franka/FrankaConfig.cmake" ]; then
  rm -rf "$root/libfranka-0.9.2" "$root/build"
  mkdir -p "$root"
  tar xzf "$archive" -C "$root"
  cmake -S "$root/libfranka-0.9.2" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DBUILD_TESTS=OFF -DBUILD_EXAMPLES=OFF -DCMAKE_INSTALL_PREFIX="$root/prefix" > "$root/libfranka-configure.log"
  cmake --build "$root/build" --parallel "$jobs" > "$root/libfranka-build.log"
  cmake --install "$root/build" > /dev/null
fi
cmake -S . -B "$root/codex" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$root/prefix" \
      -DCODEX_BUILD_TESTS=OFF -DCODEX_BUILD_BENCHMARKS=OFF -DCODEX_WARNINGS_AS_ERRORS=ON \
      | tee "$root/codex-configure.log" | grep "libfranka" || true
grep -q "libfranka 0.9.2 found" "$root/codex-configure.log" || {
  echo "codex: the second build did not find libfranka 0.9.2" >&2
  exit 1
}
cmake --build "$root/codex" --parallel "$jobs" --target codex-run-policy
program="$root/codex/examples/franka_leap/codex-run-policy"
ldd "$program" | grep "libfranka" > /dev/null || {  # not grep -q: under pipefail its early exit can SIGPIPE ldd
  echo "codex: $program is not linked against libfranka" >&2
  exit 1
}
echo "codex: codex-run-policy compiled and linked against libfranka 0.9.2 ($(ldd "$program" | grep libfranka | awk '{print $3}'))"
"$program" --help > /dev/null
