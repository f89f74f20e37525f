#!/usr/bin/env bash
# tools/demo.sh: the main job, in one command. On a fresh Debian 12 machine: install what is
# missing, build qloss, generate and prepare the bundled synthetic dataset (256 CAD-like parts of
# 12 kinds, data/README.md), train the lite model with Chamfer + quadric loss, evaluate its final
# model on the test split with the paper's metrics, render pictures, write a Markdown report, and
# print the evaluation's summary table (Chamfer x10^3 and Metro x10 median / max, as the paper's
# Table 1), the time of every step and the paths of the report and of its interactive page
# (report.html: qloss report, 3D viewers of 6 test parts, this run's and the shipped model's).
# About 10 minutes, on any machine: the training gets what is left of 9.5 minutes after the
# packages, the build and the prep
# (qloss train --time-budget), less 30 s for evaluation and pictures, and prints the epochs it chose.
#
# The recipe (README, "The demo's recipe", says why): 256 parts (232 to train, 24 to test), the
# lite preset with the encoder seeing 512 of each shape's 2500 points (--encoder-points 512: the
# kNN graph costs N^2), batch 16, Adam at lr 3e-3 multiplied by 0.3 for the last fifth of the
# epochs (--lr-step 80%), BatchNorm statistics recomputed for each epoch's weights (--bn-stats recompute).
#   QLOSS_DEMO_MINUTES=M  the whole demo's time (default 9.5); training gets what is left of it
#   QLOSS_DEMO_EPOCHS=E   train exactly E epochs instead (no time budget)
#   QLOSS_DEMO_PARTS=N    parts to generate (default 256)
#   QLOSS_DEMO_DIR=dir    where everything goes (default runs/demo); a finished step is not redone,
#                         an interrupted training continues where it stopped
set -euo pipefail
cd "$(dirname "$0")/.."
start=$SECONDS
times=()
took() { times+=("$(printf '%-10s %4d s' "$1" $((SECONDS - $2)))"); }

t=$SECONDS
source tools/install_deps.sh
qloss_install_deps
took packages $t

epochs=${QLOSS_DEMO_EPOCHS:-}
minutes=${QLOSS_DEMO_MINUTES:-9.5}
parts=${QLOSS_DEMO_PARTS:-256}
dir=${QLOSS_DEMO_DIR:-runs/demo}
jobs=$(nproc)
t=$SECONDS
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target qloss -j "$jobs"
took build $t
qloss=build/qloss
mkdir -p "$dir"

echo "== preparing the bundled dataset ($parts generated parts)"
t=$SECONDS
"$qloss" prep --synthetic "$parts" --out "$dir/data"
took prep $t

if [ -n "$epochs" ]; then
  length=(--epochs "$epochs")
  echo "== training (lite preset, chamfer + quadric, $epochs epochs)"
else
  budget=$(awk -v m="$minutes" -v used=$((SECONDS - start)) 'BEGIN { b = int(m * 60 - used - 30); print b < 60 ? 60 : b }')
  length=(--time-budget "${budget}s")
  echo "== training (lite preset, chamfer + quadric, the epochs that fit ${budget} s: what is left of $minutes min)"
fi
t=$SECONDS
if [ -f "$dir/run/last.safetensors" ]; then
  if [ -n "$epochs" ]; then "$qloss" train --resume "$dir/run" --epochs "$epochs"; else "$qloss" train --resume "$dir/run"; fi
else
  "$qloss" train --data "$dir/data" --preset lite --encoder-points 512 --loss chamfer=1,quadric=1 --batch 16 \
    --lr 3e-3 --lr-step 80% --lr-decay 0.3 --bn-stats recompute "${length[@]}" --out "$dir/run"
fi
epochs=$(sed -n 's/^ *"epochs": \([0-9]*\).*/\1/p' "$dir/run/config.json")
echo "trained $epochs epochs ($dir/run/config.json)"
took training $t

echo "== evaluating the final model (last.safetensors) on the test split"
t=$SECONDS
"$qloss" eval "$dir/run/last.safetensors" --out "$dir/eval"
# The same test parts with the model the repo ships (data/models/lite, MODEL.md: 300 epochs on these
# parts' train split plus real ABC components), for comparison.
shipped=data/models/lite
"$qloss" eval "$shipped" --data "$dir/data" --out "$dir/eval_shipped"
took eval $t

echo "== rendering"
t=$SECONDS
mkdir -p "$dir/pictures"
"$qloss" render --curves "$dir/run/metrics.csv" --out "$dir/pictures/loss_curves.png"
# Three test parts of different kinds, with holes, a flange and a bracket's arms when the split has them.
shapes=""
for kind in flange hex_nut t_bracket l_bracket plate bushing; do
  name=$(grep -m1 "^${kind}_" "$dir/data/test.txt" || true)
  [ -n "$name" ] && [ "$(echo "$shapes" | wc -w)" -lt 3 ] && shapes="$shapes $name"
done
[ "$(echo "$shapes" | wc -w)" -ge 3 ] || shapes=$(head -n 3 "$dir/data/test.txt")
for name in $shapes; do
  "$qloss" reconstruct "$dir/run/last.safetensors" "$dir/data/samples/$name.safetensors" --out "$dir/recon" >/dev/null
  "$qloss" render --mesh "$dir/data/samples/$name.safetensors" --points "$dir/recon/${name}_points.ply" \
    --patch-count 25 --patches "$dir/recon/${name}_patches.obj" --title "$name (test shape), trained here" \
    --out "$dir/pictures/$name.png"
  "$qloss" reconstruct "$shipped" "$dir/data/samples/$name.safetensors" --out "$dir/recon_shipped" >/dev/null
  "$qloss" render --mesh "$dir/data/samples/$name.safetensors" --points "$dir/recon_shipped/${name}_points.ply" \
    --patch-count 25 --patches "$dir/recon_shipped/${name}_patches.obj" --title "$name (test shape), the shipped model" \
    --out "$dir/pictures/${name}_shipped.png"
done
took render $t

echo "== the interactive report (qloss report)"
t=$SECONDS
"$qloss" report "$dir/run" --eval "$dir/eval/eval.csv" --compare "$shipped" --out "$dir/report.html"
took report $t

report="$dir/report.md"
{
  echo "# qloss demo report"
  echo
  echo "Lite DG-AtlasNet trained for $epochs epochs on the bundled synthetic dataset ($parts parts,"
  echo "train/test split by name hash) with Chamfer + quadric loss; the recipe is in README.md (\"The demo's"
  echo "recipe\") and every setting in run/config.json. The table is the final model (last.safetensors) on"
  echo "the test split, shapes never trained on. The paper trains 500 epochs; continue with:"
  echo "$qloss train --resume $dir/run --epochs 500"
  echo
  echo "The same run to turn in your hands, offline in any browser: [report.html](report.html) (the loss"
  echo "curves, the evaluation and 3D viewers of six test parts, this run's and the shipped model's reconstructions)."
  echo
  sed -n '3,$p' "$dir/eval/eval.md"
  echo
  echo "## The shipped model on the same test parts"
  echo
  echo "data/models/lite (its card: data/models/lite/MODEL.md): the same preset trained for 300 epochs on"
  echo "this dataset's train split plus 169 real ABC components. Its evaluation of the same test split:"
  echo
  sed -n '/^| metric/,/^$/p' "$dir/eval_shipped/eval.md"
  echo
  echo "## Loss curves"
  echo
  echo "![loss curves](pictures/loss_curves.png)"
  echo
  echo "## Reconstructions of test shapes (input mesh, input vertices, reconstruction, patch meshes)"
  for name in $shapes; do
    echo
    echo "### $name"
    echo
    echo "| ${epochs} epochs here | the shipped model |"
    echo "|---|---|"
    echo "| ![$name](pictures/$name.png) | ![$name, shipped](pictures/${name}_shipped.png) |"
  done
} > "$report"
echo
echo "== test set, the paper's metrics: trained here, $epochs epochs ($dir/eval/eval.md)"
sed -n '/^| metric/,/^| F-score/p' "$dir/eval/eval.md"
echo "== the same test set, the shipped model ($shipped, 300 epochs; $dir/eval_shipped/eval.md)"
sed -n '/^| metric/,/^| F-score/p' "$dir/eval_shipped/eval.md"
echo "== time"
printf '  %s\n' "${times[@]}"
printf '  %-10s %4d s\n' total $((SECONDS - start))
echo "report: $report"
echo "interactive report: $dir/report.html"
