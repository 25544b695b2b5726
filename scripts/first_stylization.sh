#!/usr/bin/env bash
# Regenerates docs/first-stylization.png, the README's first picture: the
# input cylinder, the result of the README's target-guided command, and the
# target, each rendered by `textr3mesh-cli render` and set side by side.
# Prints the result's vertex count for the caption. About 1 minute on 2 cores.
#   ./scripts/first_stylization.sh [CLI]
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${1:-build/app/textr3mesh-cli}
[[ -x $cli ]] || { echo "first_stylization.sh: no $cli; build first (cmake --build build)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
input=assets/meshes/cylinder.obj target=tests/data/shared/meshes/candle.obj
"$cli" stylize --mesh "$input" --target "$target" --out "$work/run" --iters 150 --n-views 2 >/dev/null
for mesh in "$input" "$work/run/mesh.ply" "$target"; do
  name=$(basename "${mesh%.*}")
  "$cli" render "$mesh" --out "$work/$name" --size 320 --azim 30 --elev 15 --radius 1.6 >/dev/null
done
python3 scripts/png_row.py docs/first-stylization.png "$work"/cylinder/view_000.png "$work"/mesh/view_000.png \
  "$work"/candle/view_000.png
tail -1 "$work/run/log.jsonl" | python3 -c 'import json,sys; print("result:", json.load(sys.stdin)["vertices"], "vertices")'
