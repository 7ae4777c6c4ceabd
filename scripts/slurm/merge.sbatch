#!/usr/bin/env bash
# The merge after a job array of shards (scripts/slurm/shard.sbatch): folds every shard's units
# in trial order into OUT/merged, the folder one run on one machine would have written.
# Environment: MGTCAL, MGTCAL_OUT, MGTCAL_SHARDS (the shard folders it expects).
#SBATCH --job-name=mgtcal-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
shards=()
for ((i = 0; i < MGTCAL_SHARDS; i++)); do shards+=("$MGTCAL_OUT/shard_$(printf %04d "$i")"); done
exec "$MGTCAL" merge "${shards[@]}" --out "$MGTCAL_OUT/merged"
