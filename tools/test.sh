#!/usr/bin/env bash
# tools/test.sh: the test command. On a fresh Debian 12 machine it installs the missing build
# packages (as root, or through sudo), configures a Release build in build/, builds everything and
# runs every test through ctest, printing the output of any test that fails.
#   QLOSS_BUILD_DIR=dir   build somewhere else (default: build, or build-asan with QLOSS_SANITIZE=1)
#   QLOSS_SANITIZE=1      the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer
#                         (-DQLOSS_SANITIZE=ON, -O2 -g): any memory error, leak or undefined
#                         behaviour fails the test that hit it. .ci/run runs both.
#   QLOSS_MPI=1           also install Open MPI and build and test qloss-mpi (-DQLOSS_MPI=ON; the
#                         release build only: the sanitizer build leaves it out). .ci/run sets it.
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/install_deps.sh
qloss_install_deps

jobs=$(nproc)
if [ "${QLOSS_SANITIZE:-0}" = 1 ]; then
  build=${QLOSS_BUILD_DIR:-build-asan}
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQLOSS_SANITIZE=ON
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  # Not under the sanitizers: the recorded training run compares losses with a fixture recorded
  # by the release build. GCC contracts a*b+c into FMAs (-ffp-contract=fast) differently once
  # the code is instrumented, and three epochs amplify that rounding past the fixture's 1e-4; the
  # same code runs under ASan in every other training test (determinism, resume, crash, faults).
  exclude="a short recorded run is reproduced"
else
  build=${QLOSS_BUILD_DIR:-build}
  mpi=()
  [ "${QLOSS_MPI:-0}" = 1 ] && mpi=(-DQLOSS_MPI=ON)
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "${mpi[@]}"
  exclude="^$"
fi
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs" -E "$exclude"
