#!/bin/sh
# The pictures of docs/worlds.md, from the repository's root: the TurtleBot3 map imported and
# drawn over its image, one generated world of each kind, and a robot trained in the imported map
# with its test runs over the map. Takes about 20 seconds.
set -e
Q=${QNAV:-target/release/qnav}
D=docs/worlds
"$Q" world import worlds/maps/tb3_world/tb3_world.yaml -o "$D/tb3_world.toml"
"$Q" world render "$D/tb3_world.toml" -o "$D/tb3_world.svg"
for k in corridors office maze; do
    "$Q" world generate --kind "$k" --seed 1 -o "$D/$k-1.toml"
    "$Q" world render "$D/$k-1.toml" -o "$D/$k-1.svg"
    rm -f "$D/$k-1.png"
done
# A trained robot in the imported map: color-GRLPR, 1,000 episodes in tb3_world, seed 0 (about
# 15 s), its best test's 20 runs drawn over the map.
T=$(mktemp -d)
"$Q" train --world "$D/tb3_world.toml" --episodes 1000 --test-every 25 --seed 0 --quiet --out "$T/run"
"$Q" eval --policy "$T/run/best-policy.qnav" --world "$D/tb3_world.toml" \
    --svg "$D/tb3_world-trajectories.svg" > /dev/null
rm -rf "$T"
