#!/usr/bin/env bash
# Trained under, tested under: policies trained for 3,000 episodes (the README's main job) under
# three profiles, each also with translation noise and wheel slip drawn per training episode
# ("~randomized"), 5 training seeds each (1000-1004, the confirmation block's first five), tested
# under four profiles: 3 noise seeds x 20 starts per policy and cell.
#   bash docs/results/transfer/confirm/study-matrix.sh
set -euo pipefail
q=${Q:-qnav}
mkdir -p confirm && cd confirm
/usr/bin/time -f "matrix %e s" $q transfer --quiet --train-profiles ideal,paper,noisy --train-repr color-grlpr,color-rlpr \
  --train-seeds 1000..1005 --train-episodes 3000 --train-randomize translation_noise_frac=0..0.3 \
  --train-randomize wheel_slip_frac=0..0.2 --test-profiles ideal,paper,noisy,slippery --seeds 3 --out matrix > matrix.txt
