#!/usr/bin/env bash
# The README's test command: install dependencies; build the examples, benchmarks, Python package,
# packaging, compile-fail and MPI tests with GCC in Release in build/ and run them on both cores; then
# build the library's unit tests under ASan + UBSan and compile every public header on its own, with
# Clang, in build-sanitize/, and run the tests (scripts/sanitizers.sh). The unit tests are built
# once, sanitized, rather than also in Release, and the header checks once, in the Clang tree: that
# halves the CI run. (A plain `cmake -S . -B build` builds both in Release as usual.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
jobs=$(nproc)
start=$(date +%s)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCODEX_BUILD_UNIT_TESTS=OFF \
  -DCODEX_CHECK_HEADERS=OFF
cmake --build build --parallel "$jobs"
ctest --test-dir build --output-on-failure --parallel "$jobs"
echo "codex test: Release build and tests took $(( $(date +%s) - start )) s"
start=$(date +%s)
bash scripts/sanitizers.sh
echo "codex test: sanitized unit tests and header checks (build and run) took $(( $(date +%s) - start )) s"
