#!/usr/bin/env bash
# tools/test.sh: the test command. On a fresh Debian 12 machine it installs the missing build
# packages (as root, or through sudo), configures a Release build in build/, builds everything and
# runs every test through ctest, printing the output of any test that fails.
#   QLOSS_BUILD_DIR=dir   build somewhere else (default: build, or build-asan with QLOSS_SANITIZE=1)
#   QLOSS_SANITIZE=1      the same suite built with AddressSanitizer + UndefinedBehaviorSanitizer
#                         (-DQLOSS_SANITIZE=ON, -O2 -g): any memory error, leak or undefined
#                         behaviour fails the test that hit it. .ci/run runs both. This build is
#                         also file by file, without precompiled headers (QLOSS_UNITY=OFF,
#                         QLOSS_PCH=OFF): a file that compiles only beside its unity batch's
#                         neighbours (an include it lacks) fails here.
#   QLOSS_MPI=0           leave qloss-mpi out. By default the release build installs Open MPI
#                         (libopenmpi-dev, openmpi-bin), builds qloss-mpi (-DQLOSS_MPI=ON) and runs
#                         its tests; the sanitizer build leaves it out.
# Both builds also install Chromium, in which tests/tools/test_report.cpp opens qloss report's page.
set -euo pipefail
cd "$(dirname "$0")/.."
mpi=${QLOSS_MPI:-1}
[ "${QLOSS_SANITIZE:-0}" = 1 ] && mpi=0
source tools/install_deps.sh
if [ "$mpi" = 1 ]; then qloss_install_deps mpi browser; else QLOSS_MPI=0 qloss_install_deps browser; fi

jobs=$(nproc)
if [ "${QLOSS_SANITIZE:-0}" = 1 ]; then
  build=${QLOSS_BUILD_DIR:-build-asan}
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQLOSS_SANITIZE=ON -DQLOSS_UNITY=OFF -DQLOSS_PCH=OFF
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
else
  build=${QLOSS_BUILD_DIR:-build}
  mpi_option=-DQLOSS_MPI=OFF
  [ "$mpi" = 1 ] && mpi_option=-DQLOSS_MPI=ON
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release "$mpi_option"
fi
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs"
