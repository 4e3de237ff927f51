#!/usr/bin/env bash
# Issue 17's named profiles on the planar and the full 3D backend, over the same
# 5 training seeds as study.sh (Table 1 policies, extracted lines):
#   qnav reproduce --out repro --seeds 5 --only table1
set -euo pipefail
source "$(dirname "$0")/policies.sh"
# The six named profiles on both backends: 20 policies x 3 noise seeds x 20 starts per cell.
/usr/bin/time -f "profiles %e s" $q transfer --quiet --policy "${P[@]}" \
  --dynamics ideal,paper,noisy,slippery,heavy,worn-motors --backend planar,full --seeds 3 --out profiles > profiles.txt
