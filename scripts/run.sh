#!/usr/bin/env bash
# README command (1): install dependencies, build, fetch the CLIP model if it
# is missing, and stylize the default mesh with the default prompt
# (assets/default_config.json). Offline, it says so in one line and runs the
# target-mesh demo instead, which needs no CLIP weights.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
cli=./build/app/textr3mesh-cli

if "$cli" fetch-model ViT-B/32; then
  "$cli" stylize --mesh assets/meshes/cylinder.obj --config assets/default_config.json \
    --out runs/default --overwrite
else
  echo "run.sh: no CLIP weights (offline?); running the target-mesh demo instead" >&2
  "$cli" generate icosphere --level 3 --out runs/sphere.obj
  "$cli" stylize --mesh runs/sphere.obj --target assets/meshes/cube.obj --iters 150 \
    --nsf-max-displacement 0.3 --learning-rate 0.005 --out runs/demo --overwrite
fi
