#!/usr/bin/env bash
# One shard of an mgtcal run, as a task of a Slurm job array: task i of an array 0..n-1 runs
# `mgtcal run|sweep SCENARIO --shard i/n` into OUT/shard_IIII (units i, i+n, ... of the run's
# (point, block of trials) units). scripts/slurm/submit.sh submits it with the merge after it.
# A task that is requeued or run again continues its shard (--resume: units already written stay).
#
# Environment (submit.sh exports it): MGTCAL (the program), MGTCAL_COMMAND (run or sweep),
# MGTCAL_SCENARIO, MGTCAL_OUT, MGTCAL_SHARDS (n), MGTCAL_ARGS (further options, space-separated,
# e.g. "--trials 100000"; the same for every task).
#SBATCH --job-name=mgtcal-shard
#SBATCH --cpus-per-task=1
set -euo pipefail
i=${SLURM_ARRAY_TASK_ID:?not a task of a job array}
n=${MGTCAL_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?}}
dir=$MGTCAL_OUT/shard_$(printf %04d "$i")
resume=()
[[ -f $dir/run.json ]] && resume=(--resume)
# shellcheck disable=SC2086  # MGTCAL_ARGS is a list of options
exec "$MGTCAL" "$MGTCAL_COMMAND" "$MGTCAL_SCENARIO" --shard "$i/$n" --out "$dir" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet "${resume[@]}" $MGTCAL_ARGS
