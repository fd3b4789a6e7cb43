#!/usr/bin/env bash
# The report's synthetic experiment (section 8.1): sets up and builds, draws the room (Figure 11),
# then runs `aspect bench synthetic`, which renders the bumpy sphere's 28 snapshots in plastic,
# metal and textured (Figure 12), reconstructs novel views beside their ground truth and the
# Unstructured Lumigraph's (Figure 13), and the torus from inside its hole. A few minutes on two
# cores. Says where the pictures and figures are.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/build.sh
aspect="$root/build/release/core/cli/aspect"
experiment="examples/sphere-experiment"
out="$root/out/sphere-experiment"
rm -rf "$out"
mkdir -p "$out"

echo "== The room (the report's Figure 11), with the sphere in each material"
for material in plastic metal textured; do
  "$aspect" synth --mesh examples/bumpy-sphere.obj --material "$material" --room \
    --camera "$experiment/room-overview.camera.json" --supersampling 2 \
    -o "$out/figure11-room-$material.png"
done
echo "== Ground truth of one snapshot as linear high-dynamic-range EXR"
"$aspect" synth --mesh examples/bumpy-sphere.obj --material metal \
  --camera "$experiment/snapshots/01.camera.json" -o "$out/snapshot-01-metal.exr"

echo "== The experiment: snapshots, novel views, leave-one-out, the torus (aspect bench synthetic)"
"$aspect" bench synthetic --pictures "$out" -o "$out/figures.json" > /dev/null

echo
echo "The room, as in Figure 11: $out/figure11-room-*.png"
echo "The 28 snapshots, as in Figure 12: $out/figure12-*-snapshots.png"
echo "Novel views (truth, Aspect, Unstructured Lumigraph, Aspect from uniform samples), as in"
echo "Figure 13: $out/figure13-*.png; the torus from inside its hole: $out/torus-inside.png"
echo "One chart's samples, uniform beside snapshot, as in Figure 9: $out/figure9-*.png"
echo "Every figure (PSNR, SSIM, leave-one-out, times): $out/figures.json"
