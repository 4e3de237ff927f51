#!/usr/bin/env bash
# Issue 35's one-field sweeps on the full 3D backend (rapier3d, the URDF robot on its wheels): the
# planar-trained RLPR and GRLPR policies of 5 of the 10 training seeds, the values of study.sh,
# 1 noise seed x 20 starts per policy and value (a full run costs about 100 planar ones).
#   qnav reproduce --out repro    # the confirmation run whose Table 1 policies these are
#   bash docs/results/transfer/confirm/study-full.sh
set -euo pipefail
REPRS="color-rlpr color-grlpr" SEEDS="1000 1001 1002 1003 1004" STUDY=confirm-full
source "$(dirname "$0")/policies.sh"
for sweep in translation_noise_frac=0,0.2,0.4,0.6,0.8,1 heading_jitter_deg=0,5,10,20,45,90 \
             wheel_slip_frac=0,0.2,0.4,0.6,0.8,1 sensor.range_sigma_m=0,0.05,0.1,0.2,0.4,0.8 \
             sensor.misread_prob=0,0.1,0.2,0.4,0.6,0.8,1 sensor.dropout_prob=0,0.1,0.2,0.3,0.5,0.8; do
  name=${sweep%%=*}
  /usr/bin/time -f "$name %e s" $q transfer --quiet --policy "${P[@]}" --backend full --sweep "$sweep" --seeds 1 --out "sweep-$name" > "sweep-$name.txt"
done
# The six named profiles on both backends, for 4 representations of the same 5 seeds.
policies "color-rlpr color-grlpr coordinates color-distance"
/usr/bin/time -f "profiles %e s" $q transfer --quiet --policy "${P[@]}" \
  --dynamics ideal,paper,noisy,slippery,heavy,worn-motors --backend planar,full --seeds 1 --out profiles > profiles.txt
