#!/usr/bin/env bash
# The main job on bundled defaults: the most complete real pipeline available.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh
OUT=${MASKCTL_OUT:-out}
mkdir -p "$OUT"
if [ -f models/default/manifest.json ]; then
  ./build/maskctl generate --prompt "a person walks forward" --seconds 8 --out "$OUT/walk"
  # The same goal spec without and with control: unconstrained generation scored by the goal
  # layer, then generation that optimises the goals (fast schedule) and reports each one.
  ./build/maskctl goals eval --goals objectives/waypoint_path.yaml --motion "$OUT/walk.npy" ||
    echo "main job: unconstrained generation does not meet every goal (expected; see above)"
  ./build/maskctl generate --goals objectives/waypoint_path.yaml --out "$OUT/path"
  ./build/maskctl goals eval --goals objectives/waypoint_path.yaml --motion "$OUT/path.npy" ||
    echo "main job: the fast control schedule did not meet every goal (see the report above)"
  # A picture of it: top view with the path target and waypoints, side view with heights.
  ./build/maskctl render --motion "$OUT/path.npy" --goals objectives/waypoint_path.yaml --out "$OUT/path.png"
else
  # No shipped weights yet: convert a real mocap clip and export it (npy, BVH, JSON).
  DATA=${MASKCTL_DATA:-../shared/data}
  ./build/maskctl convert "$DATA/bandai-namco-research-motion/sample/dataset-2_walk_normal_001.bvh" --out "$OUT/walk.npy"
  ./build/maskctl export --motion "$OUT/walk.npy" --out "$OUT/walk"
fi
echo "main job done: outputs in $OUT/"
