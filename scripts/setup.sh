#!/usr/bin/env bash
# Installs the Debian 12 packages Aspect builds with. Idempotent: when every package is already
# installed it does nothing (and needs no network).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libosd-dev libembree-dev libopenimageio-dev libpng-dev libeigen3-dev libtbb-dev
  nlohmann-json3-dev libcli11-dev libtinyobjloader-dev libtinygltf-dev
  libgtest-dev libgmock-dev
  libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri
  clang-14 libclang-rt-14-dev  # the sanitize preset and the fuzz targets (libFuzzer)
  qt6-base-dev libqt6opengl6-dev  # the editor (Qt 6 Widgets, QOpenGLWidget)
  libqt6svg6  # Qt's SVG icon engine, for the editor's icons (resources/icons)
  xvfb xauth  # an X server for the editor's GUI tests (xvfb-run)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
