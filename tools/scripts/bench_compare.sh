#!/usr/bin/env bash
# bench_compare.sh: `qloss bench` against the PyTorch baseline (tools/scripts/baseline), side by side.
#
# Usage: tools/scripts/bench_compare.sh OUT.md
# Writes a Markdown report to OUT.md (progress goes to stderr). For each workload and thread count
# it runs, RUNS times back to back: qloss bench, the baseline through run_baseline.sh (PyTorch at
# its best: glibc keeps freed memory) and the baseline in its default memory mode (plain
# OMP_NUM_THREADS=T /usr/bin/python3 bench_step.py), each reporting the median of STEPS steps
# after WARMUP; the tables give the median over the runs. Time ratio = qloss / run_baseline.sh;
# RSS ratio = qloss / default mode (the fair memory reference).
#   1. paper model, batch 4, 2500 points, at each thread count
#   2. paper model, batch 16, 2500 points
#   3. lite model, batch 16 (qloss only: bench_step.py's encoder widths are fixed)
#   4. scaling, qloss at the largest thread count: batch 2, 4, 8 at 2500 points, and 1024, 2500,
#      5000 points at batch 4 (the baseline too with SCALING_BASELINE=1: slow). No batch 1: the
#      latent's batch norm cannot train on one shape (PyTorch refuses it too).
# Environment:
#   QLOSS=path of the qloss binary (default build/qloss)   THREADS="1 2"   RUNS=3   STEPS=5   WARMUP=2
#   MESH=FILE.obj       the input of both (default $QLOSS_SHARED/data/abc/nitinagarwal__QuadricLoss/sample.obj)
#   RUNS_LARGE=N        runs of the batch-16 comparison (default RUNS; each PyTorch step there is slow)
#   NO_BASELINE=1       qloss only (also when PyTorch is not installed)
#   SCALING_BASELINE=1  the baseline in the scaling table as well
#   BENCH_TINY=1        a check that the script works, in about a minute: one run of one step, the
#                       lite model at batch 2 / 256 points instead of the paper workloads (the
#                       baseline then runs --k 10 --latent 128: not the same model, not a result)
# The full comparison takes hours with the baseline (paper batch 16: ~15 s per PyTorch step at
# 1 thread); run it on an otherwise idle machine. Not run by the tests.
set -euo pipefail

out=${1:?usage: tools/scripts/bench_compare.sh OUT.md}
root=$(cd "$(dirname "$0")/../.." && pwd)
qloss=${QLOSS:-$root/build/qloss}
bench_dir=$root/tools/scripts/baseline
# The one input mesh of both: MESH, else the ABC part under $QLOSS_SHARED (bench_step.py's default).
mesh=${MESH:-${QLOSS_SHARED:-}/data/abc/nitinagarwal__QuadricLoss/sample.obj}
py=/usr/bin/python3
threads=${THREADS:-1 2}
runs=${RUNS:-3} steps=${STEPS:-5} warmup=${WARMUP:-2}
# The workloads: qloss preset, the baseline's matching flags, batches and points.
preset=paper py_model="" small=4 large=16 points=2500
scaling_batches="2 4 8" scaling_points="1024 2500 5000" lite_batch=16
if [[ ${BENCH_TINY:-0} == 1 ]]; then
  threads=${THREADS:-1} runs=1 steps=1 warmup=0
  preset=lite py_model="--k 10 --latent 128" small=2 large=4 points=256
  scaling_batches="2 3" scaling_points="128 256" lite_batch=2
fi
[[ -x $qloss ]] || { echo "no qloss binary at $qloss (build it, or set QLOSS)" >&2; exit 2; }
if [[ ! -f $mesh ]]; then
  echo "no mesh at $mesh (set MESH=FILE.obj or QLOSS_SHARED): qloss only, on its generated part" >&2
  mesh=part NO_BASELINE=1
fi
baseline=1
if [[ ${NO_BASELINE:-0} == 1 ]]; then
  baseline=0
elif ! "$bench_dir/run_baseline.sh" 1 -c '' >/dev/null 2>&1; then  # its own check of PyTorch and OpenBLAS
  echo "PyTorch baseline unavailable (see $bench_dir/README.md): qloss only" >&2
  baseline=0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# field FILE KEY...: a value from a JSON file, nested keys in order.
field() {
  "$py" -c 'import json, sys
v = json.load(open(sys.argv[1]))
for k in sys.argv[2:]: v = v[k]
print(v)' "$@"
}
# stage_cells FILE names|rule|values: Markdown cells of a qloss bench JSON's stages (values: then
# the step, GFLOP/s executed / naive and the sgemm speed).
stage_cells() {
  "$py" -c 'import json, sys
j = json.load(open(sys.argv[1]))
s = j["stages_s"]
if sys.argv[2] == "names": print(" | ".join(s))
elif sys.argv[2] == "rule": print("|".join("---" for _ in s))
else: print(" | ".join("%.3f" % v for v in s.values()), "| %.3f | %.1f / %.1f | %.0f" % (
    j["median_step_s"], j["gflops_executed"], j["gflops_naive"], j["sgemm_gflops"]))' "$@"
}
# median NUMBER...: their median (the mean of the middle two for an even count).
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# ratio A B: A / B with 2 decimals, or n/a.
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {if (a == "n/a" || b == "n/a" || b == 0) print "n/a"; else printf "%.2f", a / b}'; }
fmt() { awk -v x="$1" -v f="$2" 'BEGIN {if (x == "n/a") print x; else printf f, x}'; }

# measure TAG T BATCH POINTS PRESET BASELINE(0|1): sets q_s q_rss q_json t_s t_rss d_s d_rss.
measure() {
  local tag=$1 t=$2 b=$3 n=$4 p=$5 with_baseline=$6 r
  local qs=() qr=() ts=() tr=() ds=() dr=()
  q_json=""
  for ((r = 1; r <= runs; r++)); do
    echo "[$tag] threads $t, run $r/$runs: qloss" >&2
    "$qloss" bench --preset "$p" --batch "$b" --points "$n" --threads "$t" --steps "$steps" --warmup "$warmup" \
      --mesh "$mesh" --json "$work/$tag.q$r.json" >"$work/$tag.q$r.log"
    qs+=("$(field "$work/$tag.q$r.json" median_s)") qr+=("$(field "$work/$tag.q$r.json" peak_rss_mb)")
    if [[ $with_baseline == 1 ]]; then
      echo "[$tag] threads $t, run $r/$runs: PyTorch (run_baseline.sh, then default memory mode)" >&2
      local args=(--mesh "$mesh" --batch "$b" --points "$n" $py_model --steps "$steps" --warmup "$warmup")
      (cd "$bench_dir" && ./run_baseline.sh "$t" bench_step.py "${args[@]}" --json "$work/$tag.t$r.json") >"$work/$tag.t$r.log"
      (cd "$bench_dir" && OMP_NUM_THREADS="$t" "$py" bench_step.py "${args[@]}" --threads "$t" \
        --json "$work/$tag.d$r.json") >"$work/$tag.d$r.log"
      ts+=("$(field "$work/$tag.t$r.json" median_s total)") tr+=("$(field "$work/$tag.t$r.json" peak_rss_mb)")
      ds+=("$(field "$work/$tag.d$r.json" median_s total)") dr+=("$(field "$work/$tag.d$r.json" peak_rss_mb)")
    fi
  done
  q_s=$(median "${qs[@]}") q_rss=$(median "${qr[@]}")
  # The run whose median step is the median over runs, for its stages.
  for ((r = 1; r <= runs; r++)); do [[ ${qs[r - 1]} == "$q_s" ]] && q_json=$work/$tag.q$r.json; done
  [[ -n $q_json ]] || q_json=$work/$tag.q1.json
  t_s=n/a t_rss=n/a d_s=n/a d_rss=n/a
  if [[ $with_baseline == 1 ]]; then
    t_s=$(median "${ts[@]}") t_rss=$(median "${tr[@]}") d_s=$(median "${ds[@]}") d_rss=$(median "${dr[@]}")
  fi
}

# comparison_table TITLE BATCH: the side-by-side table at every thread count, and qloss's stages.
comparison_table() {
  local title=$1 b=$2 t stages=""
  {
    echo "## $title"
    echo
    echo "| threads | qloss step | PyTorch step (run_baseline.sh) | time ratio qloss / PyTorch | PyTorch step (default memory) | qloss peak RSS | PyTorch peak RSS (default / run_baseline.sh) | RSS ratio qloss / default |"
    echo "|---|---|---|---|---|---|---|---|"
  } >>"$out"
  for t in $threads; do
    measure "$(echo "$title" | tr -c 'a-z0-9' _)_$t" "$t" "$b" "$points" "$preset" "$baseline"
    echo "| $t | $(fmt "$q_s" '%.3f s') | $(fmt "$t_s" '%.3f s') | $(ratio "$q_s" "$t_s") | $(fmt "$d_s" '%.3f s') |" \
      "$(fmt "$q_rss" '%.0f MB') | $(fmt "$d_rss" '%.0f') / $(fmt "$t_rss" '%.0f MB') | $(ratio "$q_rss" "$d_rss") |" >>"$out"
    stages+="| $t | $(stage_cells "$q_json" values) |"$'\n'
  done
  {
    echo
    echo "qloss's median step by stage (seconds; \`qloss bench --help\` says what each covers):"
    echo
    echo "| threads | $(stage_cells "$q_json" names) | step | GFLOP/s executed / naive | sgemm GFLOP/s |"
    echo "|---|$(stage_cells "$q_json" rule)|---|---|---|"
    printf '%s' "$stages"
    echo
  } >>"$out"
}

# scaling_row LABEL BATCH POINTS
scaling_row() {
  local t=${threads##* }
  measure "scaling_$2_$3" "$t" "$2" "$3" "$preset" "$((baseline && ${SCALING_BASELINE:-0}))"
  echo "| $1 | $(fmt "$q_s" '%.3f s') | $(awk -v s="$q_s" -v b="$2" 'BEGIN {printf "%.2f", b / s}') |" \
    "$(fmt "$q_rss" '%.0f MB') | $(fmt "$t_s" '%.3f s') | $(ratio "$q_s" "$t_s") |" >>"$out"
}

{
  echo "# qloss bench vs the PyTorch baseline"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(lscpu | sed -n 's/^Model name: *//p' | head -1), $(nproc) cores;" \
    "qloss $(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?')$(git -C "$root" diff --quiet 2>/dev/null || echo ' (modified tree)')."
  echo "Each figure: the median over $runs back-to-back runs of the median of $steps steps after $warmup warm-up."
  [[ $baseline == 1 ]] || echo "The PyTorch baseline was not run."
  [[ ${BENCH_TINY:-0} == 1 ]] && echo "**BENCH_TINY: a check of the script, not a measurement** (lite model, batch $small, $points points; the baseline ran $py_model)."
  echo
} >"$out"

comparison_table "$preset model, batch $small, $points points" "$small"
runs=${RUNS_LARGE:-$runs} comparison_table "$preset model, batch $large, $points points" "$large"

{
  echo "## lite model, batch $lite_batch, $points points (qloss only)"
  echo
  echo "| threads | step | shapes/s | peak RSS |"
  echo "|---|---|---|---|"
} >>"$out"
for t in $threads; do
  measure "lite_$t" "$t" "$lite_batch" "$points" lite 0
  echo "| $t | $(fmt "$q_s" '%.3f s') | $(awk -v s="$q_s" -v b="$lite_batch" 'BEGIN {printf "%.1f", b / s}') | $(fmt "$q_rss" '%.0f MB') |" >>"$out"
done

{
  echo
  echo "## scaling, $preset model, threads: ${threads##* }"
  echo
  echo "| workload | qloss step | shapes/s | qloss peak RSS | PyTorch step (run_baseline.sh) | time ratio |"
  echo "|---|---|---|---|---|---|"
} >>"$out"
for b in $scaling_batches; do scaling_row "batch $b, $points points" "$b" "$points"; done
for n in $scaling_points; do scaling_row "batch $small, $n points" "$small" "$n"; done
echo "wrote $out" >&2
