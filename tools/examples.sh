#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, then configures, builds and runs the two
# consumer projects in examples/ against that prefix alone (CI runs this after the tests):
# the installed CLI generates a motion and its BVH, bvh_to_joints reads that BVH back, and
# scene_goals generates under the shipped room spec.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${MASKCTL_BUILD_DIR:-build}
work=$(mktemp -d "${TMPDIR:-/tmp}/maskctl_examples.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
echo "examples: installed into $prefix ($(find "$prefix" -type f | wc -l) files)"

# The installed CLI finds its shipped weights under prefix/share/maskctl, not in this tree.
(cd "$work" && "$prefix/bin/maskctl" -q generate --prompt "a person walks forward" --length 60 --seed 1 --out "$work/walk")

for ex in bvh_to_joints scene_goals; do
  cmake -S "examples/$ex" -B "$work/$ex" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > "$work/$ex.configure.log" \
    || { cat "$work/$ex.configure.log"; exit 1; }
  cmake --build "$work/$ex" > "$work/$ex.build.log" || { cat "$work/$ex.build.log"; exit 1; }
done
"$work/bvh_to_joints/bvh_to_joints" "$work/walk.bvh" "$work/walk_from_bvh.npy"
(cd "$work" && "$work/scene_goals/scene_goals" "$prefix/share/maskctl/objectives/room.yaml" "$work/room.npy" 1)
echo "examples: both built and ran against the installed tree"
