#!/bin/sh
# The background-knowledge study of docs/worlds.md ("Background knowledge"): color-GRLPR trained
# with and without `qnav train --init-from` in generated and imported worlds, over training seeds,
# then the table and figure (scripts/background_study.py).
#
#   scripts/background_study.sh [OUT] [SEEDS]      (defaults: runs/background, 10)
#
# Every step resumes what is there (--resume), so the same command continues a study that was
# stopped, and a finished study is only tabulated again. QNAV overrides the binary
# (default target/release/qnav); NICE the niceness (default 19).
set -eu
OUT=${1:-runs/background}
SEEDS=${2:-10}
QNAV=${QNAV:-target/release/qnav}
NICE=${NICE:-19}
q() { nice -n "$NICE" "$QNAV" "$@"; }

mkdir -p "$OUT/worlds"
# Targets: a generated world and two imported maps (shipped, as docs/worlds.md uses them).
q world generate --kind corridors --seed 1 -o "$OUT/worlds/corridors-1.toml"
q world import worlds/maps/tb3_world/tb3_world.yaml -o "$OUT/worlds/tb3_world.toml"
q world import worlds/maps/qnav-room/qnav-room.yaml -o "$OUT/worlds/qnav-room.toml"

# The sources: color-GRLPR trained in the bundled corridors world (the paper's Fig. 8), seed 0,
# with landmarks (the paper's set-up) and landmark-free (every reading the unknown colour).
q train --world corridors --episodes 1000 --test-every 50 --seed 0 \
    --out "$OUT/source" --quiet --resume
q train --world corridors --episodes 1000 --test-every 50 --seed 0 --landmarks off \
    --out "$OUT/source-free" --quiet --resume

# world:episodes: budgets measured (one seed each, docs/worlds.md) to let most seeds reach 20 of 20
# without background knowledge (tb3_world's raised from 400 to 1,000 so that a sustained 20 of 20
# is reached at all); tests every 25 episodes. First every world with and without the
# source trained with landmarks, then with the landmark-free source.
TARGETS="corridors-1:500 tb3_world:1000 qnav-room:300"
train_cond() {
    world=${1%%:*}
    episodes=${1##*:}
    cond=$2
    extra=""
    [ "$cond" = with ] && extra="--init-from $OUT/source/policy.qnav"
    [ "$cond" = with-free ] && extra="--init-from $OUT/source-free/policy.qnav"
    # shellcheck disable=SC2086
    q train --world "$OUT/worlds/$world.toml" --episodes "$episodes" --test-every 25 \
        --seeds "$SEEDS" --out "$OUT/runs/$world/$cond" --quiet --resume $extra
}
for target in $TARGETS; do
    train_cond "$target" without
    train_cond "$target" with
done
for target in $TARGETS; do
    train_cond "$target" with-free
done
# shellcheck disable=SC2086
python3 scripts/background_study.py "$OUT" $(echo "$TARGETS" | tr : =)
