#!/usr/bin/env bash
# The main job: sets up, builds, and runs Aspect headlessly on the fish (report section 8.3):
# examples/fish/fish.aspect (examples/fish.obj with the nine drawings of examples/fish-views
# imported as views and its image representation baked, by examples/fish/make_fish_project.sh),
# renders with one and with four samples per direction at the imported views and between them,
# and the image representation drawn between the views on the CPU and by OpenGL (EGL, headless);
# exports the fish as a glTF asset (its pages as JPEG, and as a wavelet) and draws it by OpenGL and
# in headless Chromium. Also draws the chart pictures of every bundled example. Says where the
# pictures are; with a display, opens the fish in the editor.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/build.sh
aspect="$root/build/release/core/cli/aspect"
views="examples/fish-views"
out="$root/out/fish"
rm -rf "$out"
mkdir -p "$out/imported" "$out/between"

echo "== The fish: a project with nine hand-drawn views, its image representation baked"
project="$root/examples/fish/fish.aspect"
bash examples/fish/make_fish_project.sh "$aspect"
names=(top front back left right left-up left-down right-up right-down)

echo "== Renders at the imported views (k = 1 reproduces each drawing; k = 4 blends neighbours)"
for name in "${names[@]}"; do
  for k in 1 4; do
    "$aspect" render "$project" --camera "$views/$name.camera.json" -k "$k" \
      -o "$out/imported/$name-k$k.png"
  done
  printf '%s, one sample per direction against the drawing: ' "$name"
  "$aspect" eval "$out/imported/$name-k1.png" "$views/$name.png" --margin 2
done

echo "== Renders between the imported views (k = 1: a crisp switch; k = 4: a soft blend)"
for camera in "$views"/between/*.camera.json; do
  name="$(basename "$camera" .camera.json)"
  for k in 1 4; do
    "$aspect" render "$project" --camera "$camera" -k "$k" --supersampling 2 \
      -o "$out/between/$name-k$k.png"
  done
done

echo "== The image representation (report section 7.2), drawn on the CPU and by OpenGL"
mkdir -p "$out/image"
for camera in "$views"/between/*.camera.json; do
  name="$(basename "$camera" .camera.json)"
  "$aspect" render "$project" --camera "$camera" --method image \
    -o "$out/image/$name-cpu.png"
  if "$aspect" render "$project" --camera "$camera" --gpu \
    -o "$out/image/$name-gpu.png"; then
    printf '%s, OpenGL against the CPU: ' "$name"
    "$aspect" eval "$out/image/$name-gpu.png" "$out/image/$name-cpu.png" --margin 1
  fi
done

echo "== The fish exported as a glTF asset, drawn by Aspect's OpenGL and in headless Chromium"
mkdir -p "$out/asset"
"$aspect" export "$project" -o "$out/asset/fish.glb"
node resources/web-viewer/validate.mjs "$out/asset/fish.glb" > "$out/asset/validator.json" &&
  echo "glTF-Validator: no errors or warnings ($out/asset/validator.json)"
camera="$views/between/right_front.camera.json"
if "$aspect" render --asset "$out/asset/fish.glb" --camera "$camera" -o "$out/asset/aspect.png"; then
  printf 'The asset drawn by OpenGL against the CPU image method: '
  "$aspect" eval "$out/asset/aspect.png" "$out/image/right_front-cpu.png" --margin 1
fi
if node resources/web-viewer/capture.mjs "$out/asset/fish.glb" "$camera" "$out/asset/browser.png" &&
  node resources/web-viewer/capture.mjs "$out/asset/fish.glb" "$camera" \
    "$out/asset/browser-base-colour.png" base-colour; then
  printf 'The asset in Chromium (three.js) against the CPU image method: '
  "$aspect" eval "$out/asset/browser.png" "$out/image/right_front-cpu.png" --margin 1
fi
# The same with its pages as the smooth wavelet at a coarse step: a smaller file, which the
# viewer decodes in JavaScript.
"$aspect" export "$project" -o "$out/asset/fish-wavelet.glb" --representation wavelet \
  --wavelet-step 0.064
node resources/web-viewer/validate.mjs "$out/asset/fish-wavelet.glb" \
  > "$out/asset/validator-wavelet.json" &&
  echo "glTF-Validator on the wavelet asset: no errors or warnings"
if node resources/web-viewer/capture.mjs "$out/asset/fish-wavelet.glb" "$camera" \
  "$out/asset/browser-wavelet.png"; then
  printf 'The wavelet asset in Chromium against the CPU image method: '
  "$aspect" eval "$out/asset/browser-wavelet.png" "$out/image/right_front-cpu.png" --margin 1
fi

echo "== Chart pictures of the bundled examples"
charts="$root/out/examples"
mkdir -p "$charts"
for name in cube torus genus2 fish; do
  "$aspect" charts "examples/$name.obj" --camera "examples/$name.camera.json" \
    -o "$charts/$name-charts.png"
done

echo
echo "The fish project is $project (open it in build/release/editor/aspect-editor, or render it with aspect render)."
echo "Renders at the nine imported views, one and four samples per direction: $out/imported/"
echo "Renders between them (the report's Figure 19): $out/between/"
echo "The image representation between them, on the CPU and by OpenGL: $out/image/"
echo "The fish as a glTF asset ($out/asset/fish.glb, and fish-wavelet.glb with its pages as a wavelet), drawn by OpenGL and in a browser, with its plain-viewer base colour: $out/asset/"
echo "Chart pictures of the examples: $charts/"

# With a display, the fish in the editor (headless machines stop here).
editor="$root/build/release/editor/aspect-editor"
if [ -n "${DISPLAY:-}" ] && [ -x "$editor" ]; then
  echo
  echo "Opening the fish in the editor ($editor); close its window to finish."
  "$editor" "$project"
fi
