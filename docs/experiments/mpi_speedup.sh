#!/usr/bin/env bash
# Wall time of one robot evolution on threads and on 1–4 MPI ranks (docs/cluster.md's table):
# sep-CMA-ES over all 18 joints' networks (32 candidates per generation) standing, the same run
# each time. Every configuration is run REPEATS times, interleaved, and the fastest is reported
# (other load on the machine only ever makes a run slower), both for the whole command and for
# the evolution inside it (summary.json's wall_s: without the launcher's start and MPI_Init);
# every run must write the same history.csv, or the script fails.
# Usage: docs/experiments/mpi_speedup.sh [HEXAPOD] [OUT_DIR] [REPEATS] [GENERATIONS]
set -euo pipefail
hexapod=$(realpath "${1:-build/server/hexapod}")
out=${2:-out/mpi_speedup}
repeats=${3:-3}
generations=${4:-6}
mkdir -p "$out"
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && mpirun+=(--allow-run-as-root)
evo=(evolve --task stand --optimizer cmaes --joints all --generations "$generations" --seconds 3
     --seed 1 --no-stop --checkpoint-every 0)

configs=(threads-1 threads-2 mpi-1 mpi-2 mpi-3 mpi-4)
command_of() {
  case $1 in
    threads-*) echo "$hexapod ${evo[*]} --workers ${1#threads-}" ;;
    mpi-1) echo "${mpirun[*]} -np 1 $hexapod ${evo[*]} --workers 1" ;;
    mpi-*) echo "${mpirun[*]} -np ${1#mpi-} $hexapod ${evo[*]}" ;;
  esac
}

declare -A best inner
for ((r = 1; r <= repeats; r++)); do
  for c in "${configs[@]}"; do
    rm -rf "$out/$c"
    start=$(date +%s.%N)
    $(command_of "$c") --out "$out/$c" >"$out/$c.log" 2>&1
    end=$(date +%s.%N)
    wall=$(echo "$end - $start" | bc)
    if [ "$c" != threads-1 ] && ! cmp -s "$out/threads-1/history.csv" "$out/$c/history.csv"; then
      echo "$c: history.csv differs from threads-1" >&2
      exit 1
    fi
    run_s=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["wall_s"])' \
      "$out/$c/summary.json")
    if [ -z "${best[$c]:-}" ] || (($(echo "$wall < ${best[$c]}" | bc))); then best[$c]=$wall; fi
    if [ -z "${inner[$c]:-}" ] || (($(echo "$run_s < ${inner[$c]}" | bc))); then inner[$c]=$run_s; fi
    printf 'round %d  %-9s %7.2f s (evolution %.2f s)\n' "$r" "$c" "$wall" "$run_s"
  done
done

printf '\n%-9s %9s %9s %14s %9s\n' config "wall (s)" speed-up "evolution (s)" speed-up
for c in "${configs[@]}"; do
  printf '%-9s %9.2f %9.2f %14.2f %9.2f\n' "$c" "${best[$c]}" \
    "$(echo "${best[threads-1]} / ${best[$c]}" | bc -l)" "${inner[$c]}" \
    "$(echo "${inner[threads-1]} / ${inner[$c]}" | bc -l)"
done
