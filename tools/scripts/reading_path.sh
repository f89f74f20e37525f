#!/usr/bin/env bash
# reading_path.sh: the line counts docs/READING.md quotes — the plain path a reader follows (core
# without io/, fast/ and the files only the fast tier and MPI use; the plain nn/; the paper's losses,
# losses/ without compare/; the training step and loop), file by file, then its total; then, apart,
# the losses the paper compares against (losses/compare/), and the training library's files the
# loop calls for everything else (settings, data, records, shards, signals, the test hook).
#   tools/scripts/reading_path.sh          (from anywhere; counts with wc -l, comments included)
#   tools/scripts/reading_path.sh --check  exits 1 unless the plain path is within its budget of
#                                          3,500 lines and docs/READING.md quotes its count (a test)
set -euo pipefail
cd "$(dirname "$0")/../.."
budget=3500
plain=$(ls core/*.h core/*.cpp nn/*.h nn/*.cpp losses/*.h losses/*.cpp |
          grep -v -e '^core/batch_comm\.' -e '^core/profile\.' -e '^core/buffer\.h$')
plain="$plain tools/train/train_step.h tools/train/train_step.cpp tools/train/trainer.h tools/train/trainer.cpp"
compare=$(ls losses/compare/*.h losses/compare/*.cpp)
around="tools/train/train_config.h tools/train/train_config.cpp tools/train/train_data.h tools/train/train_data.cpp
        tools/train/run_records.h tools/train/run_records.cpp tools/train/shard.h tools/train/shard.cpp
        tools/train/stop_signals.h tools/train/stop_signals.cpp tools/train/inject_nan.h tools/train/inject_nan.cpp
        tools/train/update_bn.h tools/train/update_bn.cpp"
if [ "${1:-}" = "--check" ]; then
  # shellcheck disable=SC2086
  total=$(cat $plain | wc -l)
  quoted=$(awk -v n="$total" 'BEGIN { printf "%d,%03d", n / 1000, n % 1000 }')
  [ "$total" -le "$budget" ] || { echo "the plain path is $total lines, over its budget of $budget"; exit 1; }
  grep -q "\*\*$quoted lines\*\*" docs/READING.md ||
    { echo "docs/READING.md does not quote the plain path's $quoted lines (tools/scripts/reading_path.sh)"; exit 1; }
  echo "the plain path: $total lines, within $budget; docs/READING.md quotes it"
  exit 0
fi
echo "the plain path:"
# shellcheck disable=SC2086
wc -l $plain | sort -k2
echo "the comparison losses (not on the plain path):"
# shellcheck disable=SC2086
wc -l $compare | sort -k2
echo "around the loop (not on the plain path):"
# shellcheck disable=SC2086
wc -l $around | sort -k2
