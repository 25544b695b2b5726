#!/usr/bin/env bash
# Regenerates engine/stylize/src/memory_measurements.inc (the memory model's
# data) and docs/memory.md (the measurements beside the model's predictions,
# and its error). Each row is a fresh process of r3m_measure_memory: three
# iterations on an icosphere, peak memory less the use before the first.
# One at a time (a neighbour's pages do not count, but its CPU time slows
# nothing that matters here): about 10 minutes on 2 cores.
#
#   ./scripts/measure_memory.sh            # BUILD=build to change
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD:-build}
tool=$build/tests/stylize/r3m_measure_memory
inc=engine/stylize/src/memory_measurements.inc
doc=docs/memory.md
[[ -x $tool ]] || { echo "measure_memory.sh: no $tool; build first (cmake --build $build)" >&2; exit 2; }

# guidance precision level views render_size: the sizes a run meets (2.5k to
# 164k vertices, 2 to 8 views per set, 112 to 320 px) and each guidance.
rows=(
  "target L 4 5 224" "target L 5 5 224" "target L 6 5 224" "target L 7 5 224"
  "target L 6 2 224" "target L 6 5 112" "target L 5 8 320"
  "tiny L 5 5 224" "tiny L 6 5 224"
  "vitb32 L 4 5 224" "vitb32 L 6 5 224" "vitb32 L 5 2 224" "vitb32 L 5 5 112" "vitb32 L 7 5 224"
)
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
echo "// precision, vertices, images, render_size, retained_elements, guidance_parameters, resident_mib, address_mib" > "$tmp"
echo "// Written by scripts/measure_memory.sh on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))." >> "$tmp"
for precision in fp32 bf16; do
  for row in "${rows[@]}"; do
    read -r guidance _ level views size <<< "$row"
    echo "measure_memory.sh: $guidance $precision level $level, $views views, $size px" >&2
    "$tool" "$guidance" "$precision" "$level" "$views" "$size" >> "$tmp"
  done
done
mv "$tmp" "$inc"
trap - EXIT
cmake --build "$build" --target r3m_measure_memory >/dev/null
"$tool" --report > "$doc.tmp"
mv "$doc.tmp" "$doc"
echo "measure_memory.sh: wrote $inc and $doc" >&2
