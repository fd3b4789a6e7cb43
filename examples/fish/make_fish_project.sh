#!/usr/bin/env bash
# Makes examples/fish/fish.aspect: the fish (examples/fish.obj) with its nine drawings
# (examples/fish-views, the report's section 8.3) imported as views, one sample per direction,
# and its image representation baked, so that the editor opens it ready to orbit and paint.
# By the `aspect` command line only, as a user would; run after building (scripts/build.sh).
#
# Usage: examples/fish/make_fish_project.sh [ASPECT]   (default: build/release/core/cli/aspect)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
aspect="${1:-$root/build/release/core/cli/aspect}"
views="$root/examples/fish-views"
project="$here/fish.aspect"

"$aspect" new --mesh "$root/examples/fish.obj" -o "$project" --force
for name in top front back left right left-up left-down right-up right-down; do
  "$aspect" add-view "$project" --name "$name" --camera "$views/$name.camera.json" \
    --image "$views/$name.png"
done
"$aspect" bake "$project"
"$aspect" show "$project"
