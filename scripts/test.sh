#!/usr/bin/env bash
# The README's test command: install dependencies, build everything (library tests, examples,
# benchmarks) in build/, and run the whole CTest suite on both cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
jobs=$(nproc)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build --parallel "$jobs"
ctest --test-dir build --output-on-failure --parallel "$jobs"
