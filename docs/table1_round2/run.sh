#!/usr/bin/env bash
# Table 1, round 2 (issue #28): real ABC train/test, generated parts as a second test block.
# Every invocation resumes; rerun this script after any interruption.
set -u
cd /work/runs/t2
E=${E:-150}
main=chamfer,quadric_chamfer-lr0.001,quadric_chamfer
rest=normal,surface,quadric,normal_chamfer,surface_chamfer
for pass in "1 $main" "2 $main" "3 $main" "1 $main,$rest"; do
  set -- $pass
  ./qloss experiment table1 --data real --test real,parts --out seed$1 --epochs $E --seed $1 --threads 2 --rows $2 || exit $?
done
echo ALL DONE
