#!/bin/sh
# The pictures of docs/worlds.md, from the repository's root: the TurtleBot3 map imported and
# drawn over its image, and one generated world of each kind. Takes a second.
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
