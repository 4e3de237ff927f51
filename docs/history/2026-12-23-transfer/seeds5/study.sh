#!/usr/bin/env bash
# Issue 17's one-field sweeps over 5 training seeds of 4 representations (Table 1 policies,
# extracted lines): qnav reproduce --out repro --seeds 5 --only table1
set -euo pipefail
source "$(dirname "$0")/policies.sh"
for sweep in translation_noise_frac=0,0.1,0.2,0.3,0.4 wheel_slip_frac=0,0.1,0.2,0.3 \
             sensor.range_sigma_m=0,0.02,0.05,0.1 sensor.misread_prob=0,0.05,0.1,0.2 sensor.dropout_prob=0,0.05,0.1,0.2; do
  name=${sweep%%=*}
  /usr/bin/time -f "$name %e s" $q transfer --quiet --policy "${P[@]}" --sweep "$sweep" --seeds 3 --out "sweep-$name" > "sweep-$name.txt"
done
