#!/usr/bin/env bash
# Submits an mgtcal run to Slurm: a job array of SHARDS tasks (scripts/slurm/shard.sbatch), then
# a merge job that starts when every task has succeeded (--dependency=afterok). The result is in
# OUT/merged, the same bytes as `mgtcal run|sweep SCENARIO` on one machine (timing aside).
#
# Usage: scripts/slurm/submit.sh [--shards N] [--cpus C] [--wait] [--mgtcal PATH] run|sweep SCENARIO OUT [OPTION...]
#   --shards N   array tasks (default 8); more than the run has units is fine (empty shards)
#   --cpus C     CPUs (and mgtcal threads) per task (default 1)
#   --wait       return when the merge job has ended, with its exit status
#   --mgtcal P   the program (default: build/app/mgtcal next to this script, else mgtcal on PATH)
#   OPTION...    passed to every shard, e.g. --trials 100000 --unit-trials 250 (no spaces inside)
# OUT must be on a file system every node sees. Prints the two job ids.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
shards=8 cpus=1 wait=() mgtcal=
while [[ $# -gt 0 ]]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --wait) wait=(--wait); shift ;;
    --mgtcal) mgtcal=$2; shift 2 ;;
    *) break ;;
  esac
done
[[ $# -ge 3 ]] || { sed -n '2,13p' "$0" >&2; exit 2; }
command=$1 scenario=$2 out=$3
shift 3
[[ $command == run || $command == sweep ]] || { echo "submit.sh: the command is run or sweep" >&2; exit 2; }
if [[ -z $mgtcal ]]; then
  mgtcal=$here/../../build/app/mgtcal
  [[ -x $mgtcal ]] || mgtcal=$(command -v mgtcal || true)
fi
[[ -x $mgtcal ]] || { echo "submit.sh: mgtcal not found (build it, or pass --mgtcal)" >&2; exit 2; }
mgtcal=$(cd "$(dirname "$mgtcal")" && pwd)/$(basename "$mgtcal")
scenario=$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")
mkdir -p "$out/logs"
out=$(cd "$out" && pwd)
export MGTCAL=$mgtcal MGTCAL_COMMAND=$command MGTCAL_SCENARIO=$scenario MGTCAL_OUT=$out MGTCAL_SHARDS=$shards
export MGTCAL_ARGS="$*"
array=$(sbatch --parsable --array="0-$((shards - 1))" --cpus-per-task="$cpus" --export=ALL \
  --output="$out/logs/shard_%a.out" "$here/shard.sbatch")
array=${array%%;*}
echo "submit.sh: shards: job array $array ($shards tasks)"
merge_args=(--parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --export=ALL
  --output="$out/logs/merge.out")
if ((${#wait[@]})); then
  echo "submit.sh: merge after it; waiting"
  set +e
  sbatch "${merge_args[@]}" --wait "$here/merge.sbatch" >/dev/null
  code=$?
  set -e
  echo "submit.sh: merge ended with exit status $code; results in $out/merged"
  exit $code
fi
merge=$(sbatch "${merge_args[@]}" "$here/merge.sbatch")
echo "submit.sh: merge: job ${merge%%;*} (after $array); results in $out/merged"
