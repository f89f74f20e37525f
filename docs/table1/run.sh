#!/usr/bin/env bash
# Table 1, round 2 (issue #28): the commands that made docs/table1.md and this folder, in the order
# they ran. Every step resumes or is cached: run it again after any interruption.
#   QLOSS=path/to/qloss (default build/qloss)   SHARED=../shared (the ABC meshes; not in the repo)
set -euo pipefail
qloss=${QLOSS:-build/qloss}
shared=${SHARED:-../shared}
out=${OUT:-runs/table1}
mkdir -p "$out" && cd "$out"
case $qloss in /*) ;; *) qloss=$OLDPWD/$qloss ;; esac
case $shared in /*) ;; *) shared=$OLDPWD/$shared ;; esac

# Data: the 127 real ABC meshes (191 components: 169 train, 22 test by prep's hash split) and, as a
# second test block only, 384 generated parts (34 test).
[ -f real/test.txt ] || "$qloss" prep "$shared/data/abc" "$shared/data/abc_more" --out real
[ -f parts/test.txt ] || "$qloss" prep --synthetic 384 --out parts

# Training: the lite preset, 150 epochs a row, on the real train split. Seeds 1-3 for Chamfer and
# Quadric + Chamfer at both rates, then seed 1 for the paper's other rows.
main=chamfer,quadric_chamfer-lr0.001,quadric_chamfer
rest=normal,surface,quadric,normal_chamfer,surface_chamfer
for pass in "1 $main" "2 $main" "3 $main" "1 $main,$rest"; do
  set -- $pass
  "$qloss" experiment table1 --data real --test real,parts --out seed$1 --epochs 150 --seed $1 --threads 2 --rows $2
done

# The seeds together: spread, the paper's numbers, paired per-shape statistics, term balance.
"$qloss" experiment summary seed1 seed2 seed3 --out summary

# Sharp edges against ABC's own annotations: the annotated shapes (all in the train split).
for s in 1 2 3; do
  for r in chamfer quadric_chamfer-lr0.001 quadric_chamfer; do
    "$qloss" eval seed$s/rows/$r --data real --split all --annotated --threads 2 --out annotated/seed$s/$r
  done
done

# Loss curves of seed 1's main rows.
for r in chamfer quadric_chamfer-lr0.001 quadric_chamfer; do
  "$qloss" render --curves seed1/rows/$r/metrics.csv --out curves_$r.png
done
