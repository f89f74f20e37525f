#!/usr/bin/env bash
# reading_path.sh: the line counts docs/READING.md quotes — the plain path a reader follows (core
# without io/, fast/ and the files only the fast tier and MPI use; the plain nn/; the paper's losses,
# losses/ without compare/; the training step and loop), file by file, then its total; then, apart,
# the losses the paper compares against (losses/compare/), and the training library's files the
# loop calls for everything else (settings, data, records, shards, signals, the test hook).
#   tools/scripts/reading_path.sh        (from anywhere; counts with wc -l, comments included)
set -euo pipefail
cd "$(dirname "$0")/../.."
plain=$(ls core/*.h core/*.cpp nn/*.h nn/*.cpp losses/*.h losses/*.cpp |
          grep -v -e '^core/batch_comm\.' -e '^core/profile\.' -e '^core/buffer\.h$')
plain="$plain tools/train/train_step.h tools/train/train_step.cpp tools/train/trainer.h tools/train/trainer.cpp"
compare=$(ls losses/compare/*.h losses/compare/*.cpp)
around="tools/train/train_config.h tools/train/train_config.cpp tools/train/train_data.h tools/train/train_data.cpp
        tools/train/run_records.h tools/train/run_records.cpp tools/train/shard.h tools/train/shard.cpp
        tools/train/stop_signals.h tools/train/stop_signals.cpp tools/train/inject_nan.h tools/train/inject_nan.cpp
        tools/train/update_bn.h tools/train/update_bn.cpp"
echo "the plain path:"
# shellcheck disable=SC2086
wc -l $plain | sort -k2
echo "the comparison losses (not on the plain path):"
# shellcheck disable=SC2086
wc -l $compare | sort -k2
echo "around the loop (not on the plain path):"
# shellcheck disable=SC2086
wc -l $around | sort -k2
