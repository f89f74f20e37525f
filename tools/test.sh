#!/usr/bin/env bash
# tools/test.sh: the test command. On a fresh Debian 12 machine it installs the missing build
# packages (as root, or through sudo), configures a Release build in build/, builds everything and
# runs every test through ctest, printing the output of any test that fails.
#   QLOSS_BUILD_DIR=dir   build somewhere else (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/install_deps.sh
qloss_install_deps

build=${QLOSS_BUILD_DIR:-build}
jobs=$(nproc)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs"
