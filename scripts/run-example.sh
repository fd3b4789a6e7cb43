#!/usr/bin/env bash
# The main job: sets up, builds, and runs Aspect headlessly on the bundled examples, then says
# where the pictures are.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/build.sh
aspect="$root/build/release/core/cli/aspect"
out="$root/out/examples"
mkdir -p "$out"
for name in cube torus genus2 fish; do
  mesh="examples/$name.obj"
  "$aspect" info "$mesh"
  "$aspect" charts "$mesh" --camera "examples/$name.camera.json" -o "$out/$name-charts.png"
done
echo
echo "Chart pictures of the examples are in $out:"
ls -1 "$out"/*.png
