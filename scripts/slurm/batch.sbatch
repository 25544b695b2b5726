#!/bin/bash
# One Slurm array task per manifest line: task K runs job K of the manifest
# (textr3mesh-cli batch reads SLURM_ARRAY_TASK_ID). docs/batch.md explains it.
#
#   N=$(grep -c '[^[:space:]]' jobs.jsonl)          # jobs = non-blank lines
#   sbatch --array=0-$((N - 1)) scripts/slurm/batch.sbatch jobs.jsonl runs/batch [--<field> VALUE ...]
#
# Every task rebuilds DIR/summary.json and summary.html (under a lock), so the
# summary is complete when the array has ended. Resubmit the same array after
# a time limit: finished jobs are skipped, interrupted ones resume.
# TEXTR3MESH_CLI names the executable (default: textr3mesh-cli on PATH).
#SBATCH --job-name=textr3mesh-batch
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --output=textr3mesh-batch-%A_%a.out
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-N batch.sbatch JOBS.jsonl OUT_DIR [batch options]" >&2
  exit 2
fi
manifest=$1
out=$2
shift 2
# exec: Slurm's SIGTERM (time limit, scancel) reaches the CLI itself, which
# checkpoints the running job before it exits.
exec "${TEXTR3MESH_CLI:-textr3mesh-cli}" --threads "${SLURM_CPUS_PER_TASK:-0}" batch "$manifest" --out "$out" "$@"
