#!/usr/bin/env bash
# `hexapod evolve`, `hexapod sweep` and `hexapod run` under OpenMPI's mpirun on this machine
# (docs/cluster.md): 3 ranks on 2 cores (--oversubscribe; --allow-run-as-root as root) write the
# same outputs as the threaded runs; a worker rank killed mid-run is named, leaves a checkpoint,
# and a threaded --resume ends exactly where the uninterrupted run ends; commands that do not run
# under MPI are refused.
# Usage: HEXAPOD=path/to/hexapod bash tests/cli/mpi_test.sh
set -euo pipefail

. "$(dirname "$0")/lib.sh"
command -v mpirun >/dev/null || { echo "FAIL: mpirun not found (apt-get install openmpi-bin)"; exit 1; }
MPIRUN=(mpirun --allow-run-as-root --oversubscribe)

# same_json A B: equal JSON documents but for their top-level wall_s (and result.json's timing).
same_json() {
  python3 - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for d in (a, b):
    d.pop("wall_s", None)
    d.pop("timing", None)
if a != b:
    keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    sys.exit("%s and %s differ in %s" % (sys.argv[1], sys.argv[2], keys))
PY
}
# same_run A B: an evolution's outputs are the same bytes (summary and checkpoint: but wall_s).
same_run() {
  cmp "$1/history.csv" "$2/history.csv" && diff -r "$1/models" "$2/models" >/dev/null &&
    same_json "$1/summary.json" "$2/summary.json" && same_json "$1/checkpoint.json" "$2/checkpoint.json"
}
# alive PID: running (a zombie has ended; here PID 1 may be slow to reap what mpirun leaves).
alive() { [[ -r /proc/$1/stat ]] && ! grep -q ') [ZX] ' "/proc/$1/stat"; }
generation() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["generation"])' "$1" 2>/dev/null || echo 0; }

# A stand evolution: sep-CMA-ES over two joints' networks (1376 weights, 25 candidates per round).
evo=(evolve --task stand --optimizer cmaes --joints leg1.hip1,leg2.knee --generations 12
     --seconds 1 --seed 3 --checkpoint-every 1 --no-stop)

# --- the same evolution threaded, on 3 ranks and on 1 rank -------------------------------------
run "${evo[@]}" --workers 2 --out threads
check "threaded evolution runs" test "$rc" -eq 0
run_cmd "${MPIRUN[@]}" -np 3 "$HEXAPOD" "${evo[@]}" --out mpi3
check "evolution on 3 ranks runs" test "$rc" -eq 0
check "it says where the candidates ran" grep -q "on 2 MPI worker ranks" out.txt
check "3 ranks write the threaded run's outputs" same_run threads mpi3
run_cmd "${MPIRUN[@]}" -np 1 "$HEXAPOD" "${evo[@]}" --workers 2 --out mpi1
check "evolution on 1 rank (its threads) runs" test "$rc" -eq 0
check "1 rank writes the threaded run's outputs" same_run threads mpi1

# --- a worker rank killed mid-run ----------------------------------------------------------------
mkdir pids
rc=0
HEXAPOD_MPI_PID_DIR=$tmp/pids "${MPIRUN[@]}" -np 3 "$HEXAPOD" "${evo[@]}" --out killed \
  >out.txt 2>err.txt &
launcher=$!
for _ in $(seq 600); do  # until generation 2 is checkpointed (at most 60 s)
  [[ -f pids/rank-1.pid && $(generation killed/checkpoint.json) -ge 2 ]] && break
  sleep 0.1
done
read -r victim _ <pids/rank-1.pid
read -r rank0 _ <pids/rank-0.pid
read -r rank2 _ <pids/rank-2.pid
kill -9 "$victim"
wait "$launcher" || rc=$?
check "the run fails when a worker dies" test "$rc" -ne 0
check "the dead worker is named" grep -q "worker rank 1 (pid $victim on .*) died" err.txt
check "it says how to resume" grep -q "resume with: hexapod evolve --resume killed" err.txt
done_at=$(generation killed/checkpoint.json)
check "the checkpoint is of a generation before the end" test "$done_at" -ge 2 -a "$done_at" -lt 12
check "no rank is left running" eval "! alive $rank0 && ! alive $rank2"
check "no outputs of the unfinished run" test ! -e killed/summary.json
run evolve --resume killed --workers 2
check "a threaded --resume finishes it" test "$rc" -eq 0
check "resumed, it ends where the uninterrupted run ends" same_run threads killed

# --- the gain sweep ------------------------------------------------------------------------------
sweep=(sweep --kp 0.5:10:0.5 --ki 0.5:10:0.5 --seconds 3)
run "${sweep[@]}" --workers 2 --out threads.csv --picture threads.png
check "threaded sweep runs" test "$rc" -eq 0
run_cmd "${MPIRUN[@]}" -np 3 "$HEXAPOD" "${sweep[@]}" --out mpi3.csv --picture mpi3.png
check "sweep on 3 ranks runs" test "$rc" -eq 0
check "the sweep says where the pairs ran" grep -q "on 2 MPI worker ranks" err.txt
check "the sweep CSV is byte-identical" cmp threads.csv mpi3.csv
check "the CSV has every pair" test "$(wc -l <mpi3.csv)" -eq 401
check "the heat map is byte-identical" cmp threads.png mpi3.png

# --- hexapod run: job specs -----------------------------------------------------------------------
cat >evolve.json <<'JSON'
{"kind": "evolve", "task": "walk", "optimizer": "de", "joints": ["leg3.hip2"], "population": 8,
 "generations": 3, "seconds": 1, "seed": 9, "picture": false}
JSON
cat >sweep.json <<'JSON'
{"kind": "sweep", "kp": {"start": 1, "stop": 8, "step": 1}, "ki": {"start": 1, "stop": 8, "step": 1},
 "seconds": 2, "picture": false}
JSON
cat >simulate.json <<'JSON'
{"kind": "simulate", "seconds": 1}
JSON
for kind in evolve sweep; do
  run run $kind.json --out run-$kind-threads --workers 2
  check "threaded run of $kind.json" test "$rc" -eq 0
  run_cmd "${MPIRUN[@]}" -np 3 "$HEXAPOD" run $kind.json --out run-$kind-mpi
  check "run of $kind.json on 3 ranks" test "$rc" -eq 0
  check "$kind job: the same result.json but for timing" \
    same_json run-$kind-threads/result.json run-$kind-mpi/result.json
  for a in $(python3 -c 'import json,sys; print(" ".join(a["name"] for a in json.load(open(sys.argv[1]))["job"]["artifacts"]))' run-$kind-mpi/result.json); do
    case $a in
      summary.json | checkpoint.json) check "$kind job: $a the same" same_json run-$kind-threads/$a run-$kind-mpi/$a ;;
      *) check "$kind job: $a byte-identical" cmp run-$kind-threads/$a run-$kind-mpi/$a ;;
    esac
  done
done

# A parent cancels `hexapod run --stdin-cancel` on 3 ranks through stdin (as the server does): the
# checkpoint is written, and a threaded --resume ends where the uninterrupted job ends.
cat >long.json <<'JSON'
{"kind": "evolve", "task": "stand", "optimizer": "cmaes", "joints": ["leg1.hip1"], "population": 8,
 "generations": 400, "seconds": 1, "seed": 4, "checkpoint_every": 1, "stop_at_target": false,
 "picture": false}
JSON
rc=0
mkfifo control
"${MPIRUN[@]}" -np 3 "$HEXAPOD" run long.json --out run-cancel --stdin-cancel <control \
  >out.txt 2>err.txt &
launcher=$!
exec 3>control
for _ in $(seq 600); do [[ $(generation run-cancel/checkpoint.json) -ge 2 ]] && break; sleep 0.1; done
echo cancel >&3
exec 3>&-
wait "$launcher" || rc=$?
check "cancelled through stdin, the job stops (exit 1)" test "$rc" -eq 1
check "and says so" grep -q "hexapod run: cancelled" err.txt
stopped_at=$(generation run-cancel/checkpoint.json)
check "its checkpoint is before the end" test "$stopped_at" -ge 2 -a "$stopped_at" -lt 400
# Resumed to two generations past the checkpoint, against the same job uninterrupted.
python3 - "$((stopped_at + 2))" <<'PY'
import json, sys
spec = json.load(open("long.json"))
spec["generations"] = int(sys.argv[1])
json.dump(spec, open("short.json", "w"))
PY
run run short.json --out run-cancel --resume --workers 2
check "a threaded --resume finishes the cancelled job" test "$rc" -eq 0
run run short.json --out run-short --workers 2
check "as the uninterrupted job ends" cmp run-cancel/history.csv run-short/history.csv

# --- what does not run under MPI -----------------------------------------------------------------
run_cmd "${MPIRUN[@]}" -np 2 "$HEXAPOD" simulate --seconds 1
check "simulate under MPI is refused (exit 2)" test "$rc" -eq 2
check "with a reason" grep -q "hexapod simulate: does not run under MPI" err.txt
run_cmd "${MPIRUN[@]}" -np 2 "$HEXAPOD" evolve --problem rastrigin --generations 5 --seeds 1-2
check "Rastrigin studies under MPI are refused (exit 2)" test "$rc" -eq 2
check "naming --problem" grep -q "rastrigin does not run under MPI" err.txt
run_cmd "${MPIRUN[@]}" -np 2 "$HEXAPOD" run simulate.json --out run-simulate
check "a simulate job under MPI is refused (exit 2)" test "$rc" -eq 2
check "naming the kind" grep -q "a simulate job does not run under MPI" err.txt
check "and writes nothing" test ! -e run-simulate
run_cmd "${MPIRUN[@]}" -np 2 "$HEXAPOD" evolve --task stand --generations 0 --out bad
check "bad input under MPI exits 2" test "$rc" -eq 2
run --version
check "without mpirun the binary starts as before" test "$rc" -eq 0

finish
