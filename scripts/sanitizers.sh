#!/usr/bin/env bash
# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer, and every public header
# compiled on its own, in build-sanitize/, with Clang: the library's unit tests (run-file readers and
# their fuzz test among them), the hardware adapter's (the Dynamixel driver, its fuzzed packet parser
# and the simulated bus) and the VLM client's. Any finding aborts the test that made it, so the run
# fails.
#
# Clang here and GCC in the Release tree (scripts/test.sh): the test command compiles codex with
# both compilers a user is likely to have, and Clang compiles this tree in about 0.6 of GCC's time
# (benchmarks/README.md, "Where the test command's time goes").
#
# One configure with the examples on; one build of only the targets named below (the unit tests,
# the header checks, the adapter's and the VLM client's tests), so that the two cores share one
# queue. MPI is found so that its header is checked too; its two-rank tests run in the Release tree.
# -g1 (line tables, no variable info; set as the Debug flags, which CMake appends): stack traces
# keep file:line, and the build is a third faster.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
jobs=$(nproc)
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_COMPILER=clang++ \
  -DCODEX_BUILD_EXAMPLES=ON -DCODEX_BUILD_BENCHMARKS=OFF -DCODEX_CHECK_HEADERS=ON \
  -DCODEX_BUILD_PYTHON=OFF -DCODEX_WITH_MPI=ON -DCMAKE_CXX_FLAGS_DEBUG=-g1 \
  -DCMAKE_CXX_FLAGS="-O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
targets=(codex_unit_tests codex_header_checks franka_leap_dynamixel_test franka_leap_robot_test)
# The VLM client is built when libcurl is found.
if ninja -C build-sanitize -t targets all | grep -q '^vlm_test:'; then
  targets+=(vlm_test)
fi
cmake --build build-sanitize --parallel "$jobs" --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
# Leaks inside third-party libraries codex cannot free (each one explained in the file).
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan_suppressions.txt:print_suppressions=0"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The library's and the hardware adapter's unit tests (label unit); the examples' own tests need
# the programs, which this tree does not build, and the VLM client's run below (label vlm).
ctest --test-dir build-sanitize --output-on-failure --parallel "$jobs" -L unit -LE examples
# The VLM client's failure paths (non-UTF-8 and random replies, oversized bodies, cancel, an absent
# server) on loopback; the tests that render through EGL stay out.
if [[ " ${targets[*]} " == *" vlm_test "* ]]; then
  build-sanitize/examples/vlm/vlm_test --gtest_brief=1 \
    --gtest_filter='Base64.*:ChatClient.*:VlmReply.*:VlmSearch.*:VlmScorer.Malformed*:VlmScorer.NonUtf8*:VlmScorer.APoseTheCheck*'
fi
