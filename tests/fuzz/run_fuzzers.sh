#!/usr/bin/env bash
# tests/fuzz/run_fuzzers.sh: run the libFuzzer targets one after another (see README.md).
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]     (default: every target)
#
# BUILD_DIR is a QLOSS_FUZZ=ON build. Each target starts from its committed seeds
# (tests/fuzz/corpus/TARGET, only read) and keeps what it finds in BUILD_DIR/fuzz_work/TARGET;
# crashing, leaking or slow inputs land in BUILD_DIR/fuzz_work/artifacts/, the log of each run in
# BUILD_DIR/fuzz_work/TARGET.log. One fuzzing process at a time (-fork=1: a child that is restarted
# after a crash, so a finding does not end the run early), at low priority.
set -u
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]}
seconds=${2:?usage: run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]}
shift 2
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(obj ply off stl safetensors sample config)
work="$build/fuzz_work"
mkdir -p "$work/artifacts"
for t in "${targets[@]}"; do
  case $t in
    safetensors|sample|config) dict=json ;;
    *) dict=$t ;;
  esac
  mkdir -p "$work/$t"
  echo "== $t: $seconds s"
  nice -n 15 "$build/tests/fuzz/fuzz_$t" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -max_len=65536 -print_final_stats=1 -dict="$here/dict/$dict.dict" -artifact_prefix="$work/artifacts/$t-" \
    "$work/$t" "$here/corpus/$t" > "$work/$t.log" 2>&1
  echo "exit $?"
  grep -E "^#[0-9]+: cov" "$work/$t.log" | tail -1        # executions, coverage, crashes so far
  grep -E "^==[0-9]+==ERROR|^SUMMARY|Test unit written|CRASH|TIMEOUT|OOM" "$work/$t.log" | sort | uniq -c | head
done
