#!/usr/bin/env bash
# Issue 17's named profiles on the planar and the full 3D backend, over the same
# 5 training seeds as study.sh (Table 1 policies, extracted lines):
#   qnav reproduce --out repro --seeds 5 --only table1
set -euo pipefail
q=qnav
R="$PWD/repro/runs/table1"
P=()
for r in color-rlpr color-grlpr coordinates color-distance; do
  for s in 0 1 2 3 4; do P+=("$R/$r/seed-$s/best-policy.qnav"); done
done
mkdir -p study5 && cd study5
# The six named profiles on both backends: 20 policies x 3 noise seeds x 20 starts per cell.
/usr/bin/time -f "profiles %e s" $q transfer --quiet --policy "${P[@]}" \
  --dynamics ideal,paper,noisy,slippery,heavy,worn-motors --backend planar,full --seeds 3 --out profiles > profiles.txt
