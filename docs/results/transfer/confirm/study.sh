#!/usr/bin/env bash
# Issue 35's one-field sweeps of the confirmed policies on the planar backend: each field from 0
# until the most robust representation it reaches falls below 50 % success, or to the field's
# limit (a fraction or probability of 1). 50 policies x 3 noise seeds x 20 starts per value.
#   qnav reproduce --out repro    # the confirmation run whose Table 1 policies these are
#   bash docs/results/transfer/confirm/study.sh
set -euo pipefail
source "$(dirname "$0")/policies.sh"
for sweep in translation_noise_frac=0,0.2,0.4,0.6,0.8,1 rotation_noise_frac=0,0.2,0.4,0.6,0.8,1 \
             heading_jitter_deg=0,5,10,20,45,90 wheel_slip_frac=0,0.2,0.4,0.6,0.8,1 \
             sensor.range_sigma_m=0,0.05,0.1,0.2,0.4,0.8 sensor.misread_prob=0,0.1,0.2,0.4,0.6,0.8,1 \
             sensor.dropout_prob=0,0.1,0.2,0.3,0.5,0.8; do
  name=${sweep%%=*}
  /usr/bin/time -f "$name %e s" $q transfer --quiet --policy "${P[@]}" --sweep "$sweep" --seeds 3 --out "sweep-$name" > "sweep-$name.txt"
done
