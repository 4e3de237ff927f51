#!/usr/bin/env bash
# The transfer study of issue 17, on the reproduction's office policies (Table 1: 15,000 episodes,
# seeds 0 and 1 of four representations), then a train-under/test-under matrix.
set -euo pipefail
q=qnav
R="$PWD/repro/runs/table1"   # from: qnav reproduce --out repro --seeds 2
P=()
for r in color-rlpr color-grlpr coordinates color-distance; do
  for s in 0 1; do P+=("$R/$r/seed-$s/best-policy.qnav"); done
done
mkdir -p study && cd study
for sweep in translation_noise_frac=0,0.1,0.2,0.3,0.4 wheel_slip_frac=0,0.1,0.2,0.3 \
             sensor.range_sigma_m=0,0.02,0.05,0.1 sensor.misread_prob=0,0.05,0.1,0.2; do
  name=${sweep%%=*}
  /usr/bin/time -f "$name %e s" $q transfer --quiet --policy "${P[@]}" --sweep "$sweep" --seeds 3 --out "sweep-$name" > "sweep-$name.txt"
done
/usr/bin/time -f "profiles %e s" $q transfer --quiet --policy "${P[@]}" --dynamics ideal,paper,noisy,slippery,heavy,worn-motors \
  --backend planar,full --seeds 3 --out profiles > profiles.txt
/usr/bin/time -f "matrix %e s" $q transfer --quiet --train-profiles ideal,paper,noisy --train-repr color-grlpr,color-rlpr \
  --train-seeds 2 --train-episodes 3000 --train-randomize translation_noise_frac=0..0.3 --train-randomize wheel_slip_frac=0..0.2 \
  --test-profiles ideal,paper,noisy,slippery --seeds 3 --out matrix > matrix.txt
# Sensing noise where the lines come from the points: policies trained with --segments extracted.
E=extracted   # qnav train --world office --repr R --episodes 15000 --seed S --segments extracted --out extracted/office-R-extracted/seed-S
X=()
for r in color-rlpr color-grlpr; do
  for s in 0 1 2; do X+=("$E/office-$r-extracted/seed-$s/best-policy.qnav"); done
done
for sweep in sensor.range_sigma_m=0,0.02,0.05,0.1 sensor.dropout_prob=0,0.05,0.1,0.2; do
  name=${sweep%%=*}
  /usr/bin/time -f "extracted $name %e s" $q transfer --quiet --policy "${X[@]}" --sweep "$sweep" --seeds 3 --out "extracted-$name" > "extracted-$name.txt"
  /usr/bin/time -f "lidar $name %e s" $q transfer --quiet --policy "${P[@]:0:4}" --sweep "$sweep" --seeds 3 --out "lidar-$name" > "lidar-$name.txt"
done
