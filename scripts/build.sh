#!/usr/bin/env bash
# Sets up the machine (Debian packages) and builds Aspect in build/release.
# Usage: scripts/build.sh [extra cmake --build arguments]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
# CI builds with warnings as errors, so a warning cannot land unnoticed.
werror=()
[ "${CI:-}" = "true" ] && werror=(-DASPECT_WERROR=ON)
cmake --preset release "${werror[@]}" > /dev/null
cmake --build --preset release -j "$(nproc)" "$@"
