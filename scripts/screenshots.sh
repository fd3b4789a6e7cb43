#!/usr/bin/env bash
# Makes the README's pictures of the editor (resources/screenshots/editor-*.png) from the fish
# project, each once its preview has converged, under Xvfb when no display is there. Needs the
# release build (scripts/build.sh); makes examples/fish/fish.aspect if it is missing. The
# project is copied and painted on in a temporary folder, with fresh settings, so the pictures
# do not depend on what this machine's editor last did.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
editor=$PWD/build/release/editor/aspect-editor
aspect=$PWD/build/release/core/cli/aspect
out=$PWD/resources/screenshots
[ -f examples/fish/fish.aspect ] || bash examples/fish/make_fish_project.sh

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export XDG_CONFIG_HOME=$work/config XDG_DATA_HOME=$work/data XDG_RUNTIME_DIR=$work/run
mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
cp -r examples/fish/fish.aspect examples/fish/fish.aspect.d "$work/"
project=$work/fish.aspect
# Two strokes painted from the left view: a red one along the flank, a blue one under it.
cat > "$work/strokes.json" <<'JSON'
[{"colour": [0.85, 0.02, 0.02], "radius": 9, "hardness": 0.6, "opacity": 0.9,
  "points": [[195, 190], [300, 215], [420, 250]]},
 {"colour": [0.05, 0.05, 0.9], "radius": 6, "hardness": 0.6, "opacity": 0.9,
  "points": [[250, 292], [330, 300], [400, 312]]}]
JSON
"$aspect" paint "$project" --view left --strokes "$work/strokes.json" > /dev/null

run() {
  local name=$1
  shift
  if [ -n "${DISPLAY:-}" ]; then
    "$editor" "$project" "$@" --screenshot "$out/$name.png"
  else
    xvfb-run -a -s "-screen 0 1600x1000x24" "$editor" "$project" "$@" --screenshot "$out/$name.png"
  fi
}
run editor-main --view left
run editor-camera-dialog --view left --dialog camera
run editor-points-dialog --view left --dialog points
run editor-export-dialog --dialog export
run editor-coverage --view right --coverage
run editor-overlays --view right-up --overlay charts,mesh
run editor-samples --view front --overlay samples
run editor-views-dock --view left --screenshot-dock views
run editor-paint-dock --view left --screenshot-dock paint
run editor-blend-dock --view right --dock blend --screenshot-dock blend
