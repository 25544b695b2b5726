#!/usr/bin/env bash
# README command (1): install dependencies, build, fetch the CLIP model if it
# is missing (offline: one line, then go on: target-mesh guidance needs no
# CLIP), and open the viewer on the default mesh and prompt
# (assets/meshes/cylinder.obj, assets/default_config.json). Without a display
# it renders the viewer offscreen into runs/viewer.png instead.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target textr3mesh textr3mesh-cli

if ! ./build/app/textr3mesh-cli fetch-model ViT-B/32 2>/tmp/textr3mesh-fetch.log; then
  echo "run.sh: CLIP weights not downloaded ($(tail -n 1 /tmp/textr3mesh-fetch.log)); the viewer opens anyway" >&2
fi

viewer=./build/app/viewer/textr3mesh
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]]; then
  exec "$viewer" "$@"
fi
mkdir -p runs
echo "run.sh: no display; rendering the viewer offscreen to runs/viewer.png" >&2
exec "$viewer" --screenshot runs/viewer.png "$@"
