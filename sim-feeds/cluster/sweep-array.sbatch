#!/usr/bin/env bash
# Slurm job array for `bcurve sweep` (docs/sweep.md, "Slurm"): each array
# task runs one shard; the shards together are the whole sweep.
#
#   SWEEP_OUT=/scratch/sweep SWEEP_PROFILE=/scratch/freight-1h.csv \
#     sbatch --array=1-100 sim-feeds/cluster/sweep-array.sbatch [SWEEP OPTIONS...]
#
# The shard of a task is I/N with N = SLURM_ARRAY_TASK_COUNT and
# I = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 (so --array=1-N and
# --array=0-(N-1) both work; the range must be contiguous). To re-run some
# shards of an N-shard sweep, set SWEEP_SHARDS=N and give the shard numbers
# as the array ids: SWEEP_SHARDS=100 sbatch --array=7,42 ... A task whose
# manifest already exists exits at once (set SWEEP_FORCE=1 to redo it).
# Options after the script name go to `bcurve sweep` (--seed, --wagons, ...);
# they must be the same for every task of one sweep.
#
# Environment: SWEEP_OUT (output directory on a file system all nodes
# share), SWEEP_PROFILE (speed profile), BCURVE (the bcurve binary; default
# `bcurve` on PATH).
#SBATCH --job-name=bcurve-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=bcurve-sweep-%A_%a.log
set -euo pipefail

bcurve="${BCURVE:-bcurve}"
out="${SWEEP_OUT:?set SWEEP_OUT to the output directory}"
profile="${SWEEP_PROFILE:?set SWEEP_PROFILE to the speed profile file}"
id="${SLURM_ARRAY_TASK_ID:?not a Slurm array task (SLURM_ARRAY_TASK_ID is not set)}"
if [ -n "${SWEEP_SHARDS:-}" ]; then
  count="$SWEEP_SHARDS"
  shard="$id"
else
  count="${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set}"
  shard=$((id - ${SLURM_ARRAY_TASK_MIN:-1} + 1))
fi
threads="${SLURM_CPUS_PER_TASK:-$(nproc)}"

manifest="$(printf '%s/manifest/part-%06d-of-%06d.json' "$out" "$shard" "$count")"
if [ -e "$manifest" ] && [ -z "${SWEEP_FORCE:-}" ]; then
  echo "shard $shard/$count: $manifest exists, nothing to do"
  exit 0
fi
echo "shard $shard/$count on $(hostname), $threads threads"
exec "$bcurve" sweep --profile "$profile" --out "$out" --shard "$shard/$count" \
  --threads "$threads" "$@"
