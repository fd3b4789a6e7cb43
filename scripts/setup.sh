#!/usr/bin/env bash
# Installs the Debian 12 packages Aspect builds with, and the web viewer's npm packages.
# Idempotent: when everything is already installed it does nothing (and needs no network).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libosd-dev libembree-dev libopenimageio-dev libpng-dev zlib1g-dev libeigen3-dev libtbb-dev
  nlohmann-json3-dev libcli11-dev libtinyobjloader-dev libtinygltf-dev
  libgtest-dev libgmock-dev
  libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  clang-14 libclang-rt-14-dev  # the sanitize preset and the fuzz targets (libFuzzer)
  qt6-base-dev libqt6opengl6-dev  # the editor (Qt 6 Widgets, QOpenGLWidget)
  libqt6svg6  # Qt's SVG icon engine, for the editor's icons (resources/icons)
  xvfb xauth  # an X server for the editor's GUI tests (xvfb-run)
  chromium  # the web viewer's tests draw exported assets in headless Chromium
)
# node and npm, for the web viewer and the glTF validator (resources/web-viewer): Debian's, unless
# a node is already installed (another distribution of it would conflict with Debian's npm).
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
else
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The web viewer's npm packages (three, gltf-validator), at the versions its lock file names.
viewer="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/resources/web-viewer"
if [ ! -d "$viewer/node_modules/three" ] || [ ! -d "$viewer/node_modules/gltf-validator" ] ||
   [ "$viewer/package-lock.json" -nt "$viewer/node_modules/.package-lock.json" ]; then
  echo "setup: installing the web viewer's npm packages"
  npm ci --prefix "$viewer" --no-audit --no-fund --loglevel=error
fi
