#!/usr/bin/env bash
# mpirun against one process, byte for byte (CTest: mpi.*). Usage: test_mpirun.sh MGTCAL CASE
#   same_bytes  `mpirun -n N mgtcal sweep` for N = 1, 2, 3, 8 (oversubscribed) and `mpirun -n 3
#               mgtcal run` write what `mgtcal sweep` / `mgtcal run` write (timing aside)
#   dying_rank  a process killed mid-run fails the run with a message; --resume under mpirun
#               then finishes it from the units written, with the same bytes
#   other_rank  a process that reads another seed or another scenario file than process 0: the
#               run is refused (exit 2) naming the process, before anything is written
#   stopped_rank a process stopped (SIGSTOP) mid-run: after --unit-timeout its units go to the
#               others and the run is written, the same bytes; continued, it ends with the run
#   stopped_for_good a process stopped and never continued: the run is written, the same bytes, and
#               process 0 then ends every process (exit 1) with a message naming it
set -euo pipefail
mgtcal=${1:?usage: test_mpirun.sh MGTCAL CASE}
case_name=${2:?usage: test_mpirun.sh MGTCAL CASE}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/mgtcal_mpi.XXXXXX")
trap 'rm -rf "$work"' EXIT
# Root may start ranks only when it says so; oversubscribe: more ranks than cores.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
# One machine, loopback and shared memory only (no network interfaces probed).
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
mpirun=(mpirun --oversubscribe)

# The reproducible files of two output folders are the same bytes (timing aside).
same() { "$here/../../scripts/compare_runs.sh" "$1" "$2"; }

# Once mpirun LAUNCHER has written units into OUT, the process id of its process 2 (found by its
# rank in its environment); fails, showing LOG, if there is none.
process_2_once_units_are_written() {
  local launcher=$1 out=$2 log=$3 victim=
  for _ in $(seq 600); do
    compgen -G "$out/units/*.unit" >/dev/null && break
    sleep 0.05
  done
  for pid in $(pgrep -P "$launcher" || true); do
    if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=2'; then victim=$pid; fi
  done
  [[ -n $victim ]] || { echo "no process 2 found" >&2; cat "$log" >&2; return 1; }
  echo "$victim"
}

case $case_name in
  same_bytes)
    "$mgtcal" sweep "$here/small.yaml" --trials 6 --out "$work/local" --quiet --threads 2 >/dev/null
    for n in 1 2 3 8; do
      "${mpirun[@]}" -n "$n" "$mgtcal" sweep "$here/small.yaml" --trials 6 --unit-trials 2 --out "$work/mpi$n" \
        --quiet >"$work/mpi$n.log" 2>&1 || { cat "$work/mpi$n.log"; exit 1; }
      same "$work/mpi$n" "$work/local"
      # No units are left behind once the points are written.
      [[ -z $(ls "$work/mpi$n/units") ]]
      echo "mpirun -n $n sweep: same bytes"
    done
    "$mgtcal" run "$here/small.yaml" --trials 9 --out "$work/local_run" --quiet >"$work/local_run.txt"
    "${mpirun[@]}" -n 3 "$mgtcal" run "$here/small.yaml" --trials 9 --unit-trials 2 --out "$work/mpi_run" \
      --quiet >"$work/mpi_run.txt" 2>&1
    same "$work/mpi_run" "$work/local_run"
    # The summary table is printed once (by process 0), the same as a local run's.
    [[ $(grep -c '^small_mpi:' "$work/mpi_run.txt") == 1 ]]
    diff <(sed -n '/^small_mpi:/,/^mgtcal:/p' "$work/local_run.txt" | head -n -1) \
         <(sed -n '/^small_mpi:/,/^mgtcal:/p' "$work/mpi_run.txt" | head -n -1)
    echo "mpirun -n 3 run: same bytes and the same table"
    ;;
  dying_rank)
    trials=150  # long enough (some seconds) that process 2 is killed mid-run
    "$mgtcal" sweep "$here/small.yaml" --trials $trials --out "$work/local" --quiet >/dev/null
    "${mpirun[@]}" -n 3 "$mgtcal" sweep "$here/small.yaml" --trials $trials --unit-trials 3 --out "$work/cut" \
      >"$work/cut.log" 2>&1 &
    launcher=$!
    victim=$(process_2_once_units_are_written "$launcher" "$work/cut" "$work/cut.log")
    kill -9 "$victim"
    if wait "$launcher"; then echo "the run with a killed process succeeded"; cat "$work/cut.log"; exit 1; fi
    grep -Ei 'signal 9|killed' "$work/cut.log" >/dev/null || { echo "no message names the killed process:"; cat "$work/cut.log"; exit 1; }
    [[ ! -f $work/cut/manifest.json ]]  # not a finished run
    echo "killed process 2: the run failed with:"
    grep -Ei 'signal 9|killed' "$work/cut.log" | head -3
    written=$(ls "$work/cut/points" | grep -c '\.json$' || true)
    units=$(ls "$work/cut/units" | grep -c '\.unit$' || true)
    echo "left: $written finished point(s), $units unit(s)"
    "${mpirun[@]}" -n 2 "$mgtcal" sweep "$here/small.yaml" --trials $trials --unit-trials 3 --out "$work/cut" \
      --resume >"$work/resume.log" 2>&1 || { cat "$work/resume.log"; exit 1; }
    same "$work/cut" "$work/local"
    grep -E 'resumed' "$work/resume.log" | tail -1
    echo "resumed under mpirun: same bytes"
    ;;
  other_rank)
    sed 's/^seed: 3$/seed: 4/' "$here/small.yaml" >"$work/other.yaml"
    for other in "$here/small.yaml --seed 9" "$work/other.yaml"; do
      status=0
      # shellcheck disable=SC2086  # $other is a file and options
      "${mpirun[@]}" -n 1 "$mgtcal" sweep "$here/small.yaml" --trials 4 --out "$work/mixed" --quiet : \
        -n 1 "$mgtcal" sweep $other --trials 4 --out "$work/mixed" --quiet >"$work/mixed.log" 2>&1 || status=$?
      [[ $status == 2 ]] || { echo "exit $status, not 2:"; cat "$work/mixed.log"; exit 1; }
      grep -F 'process 1 of 2 runs another run than process 0 (' "$work/mixed.log" | grep -F 'seed: ' |
        grep -F ' against 3' >/dev/null || { echo "no message names process 1 and the seeds:"; cat "$work/mixed.log"; exit 1; }
      [[ ! -e $work/mixed ]] || { echo "the refused run wrote into its --out"; exit 1; }
      echo "process 1 with $other: refused with:"
      grep -F 'process 1 of 2 runs another run' "$work/mixed.log" | head -1
    done
    ;;
  stopped_rank | stopped_for_good)
    trials=60
    "$mgtcal" sweep "$here/small.yaml" --trials $trials --out "$work/local" --quiet >/dev/null
    # Silent for 2 s, a process is presumed stopped; after the run is written, 2 s more end the job.
    "${mpirun[@]}" -n 3 "$mgtcal" sweep "$here/small.yaml" --trials $trials --unit-trials 3 --unit-timeout 2 \
      --out "$work/stop" --quiet >"$work/stop.log" 2>&1 &
    launcher=$!
    victim=$(process_2_once_units_are_written "$launcher" "$work/stop" "$work/stop.log")
    kill -STOP "$victim"
    if [[ $case_name == stopped_rank ]]; then
      # Without process 2, the run is written (its manifest last); then process 2 goes on and ends.
      for _ in $(seq 2400); do
        [[ -f $work/stop/manifest.json ]] && break
        sleep 0.05
      done
      [[ -f $work/stop/manifest.json ]] || { kill -CONT "$victim"; echo "no run without process 2:"; cat "$work/stop.log"; exit 1; }
      kill -CONT "$victim"
      wait "$launcher" || { echo "the run failed:"; cat "$work/stop.log"; exit 1; }
      grep -F 'process 2 has not answered for' "$work/stop.log" || { echo "no message names process 2:"; cat "$work/stop.log"; exit 1; }
      same "$work/stop" "$work/local"
      echo "stopped process 2: its units went to the others; same bytes"
    else
      # Never continued: mpirun must end by itself (CTest's timeout is the test's limit), and
      # process 2 with it (Open MPI kills a stopped process).
      status=0
      wait "$launcher" || status=$?
      [[ $status == 1 ]] || { kill -CONT "$victim" 2>/dev/null; echo "exit $status, not 1:"; cat "$work/stop.log"; exit 1; }
      # Ended: gone, or a zombie that a container's init may never reap.
      [[ $(ps -o stat= -p "$victim" || true) =~ ^(Z.*)?$ ]] || { kill -9 "$victim"; echo "process 2 outlived mpirun"; exit 1; }
      grep -F 'process(es) 2 of 3 did not answer for another' "$work/stop.log" | grep -F 'results are complete in' ||
        { echo "no message names process 2:"; cat "$work/stop.log"; exit 1; }
      same "$work/stop" "$work/local"
      echo "process 2 stopped for good: the run is written, the same bytes, and mpirun ended with 1"
    fi
    ;;
  *) echo "unknown case $case_name" >&2; exit 2 ;;
esac
