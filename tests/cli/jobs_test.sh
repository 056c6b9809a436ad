#!/usr/bin/env bash
# `hexapod run SPEC.json` on every example of docs/examples/jobs: each succeeds, writes its result
# and artifacts, and gives the same numbers as the CLI subcommand it mirrors; bad specs exit 2,
# name the field and write nothing; Ctrl-C cancels.
# Usage: HEXAPOD=path/to/hexapod bash tests/cli/jobs_test.sh
set -euo pipefail

examples=$(realpath "$(dirname "$0")/../../docs/examples/jobs")
. "$(dirname "$0")/lib.sh"
cp "$examples"/*.json .

# result_ok DIR KIND: result.json names the kind, lists artifacts that exist, and no .partial
# file is left behind.
result_ok() {
  python3 - "$1" "$2" <<'PY'
import json, os, sys
d, kind = sys.argv[1], sys.argv[2]
r = json.load(open(os.path.join(d, "result.json")))
if r["job"]["kind"] != kind: sys.exit("kind %r" % r["job"]["kind"])
if not r["timing"]["wall_s"] >= 0: sys.exit("timing")
for a in r["job"]["artifacts"]:
    if not os.path.isfile(os.path.join(d, a["name"])): sys.exit("missing artifact " + a["name"])
    if a["role"] not in ("data", "picture", "model", "checkpoint", "log"): sys.exit(a["role"])
if any(f.endswith(".partial") for f in os.listdir(d)): sys.exit("a .partial file is left")
PY
}
# same_keys A.json B.json: every key of the CLI's document A has the same value in B.
same_keys() {
  python3 - "$1" "$2" <<'PY'
import json, sys
a, b = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
diff = [k for k in a if a[k] != b.get(k)]
if diff: sys.exit("differ: %s" % diff)
PY
}

# --- every example, in pipeline order (train and study read the record job's CSV) -----------------
for kind in record sweep step_response simulate terrain_suite train study simulate_lcnn evolve \
  evolve_walk; do
  run run "$kind.json" --out "$kind" --workers 2
  check "run $kind.json exits 0" test "$rc" -eq 0
  check "run $kind.json writes a result that lists its artifacts" result_ok "$kind" \
    "$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["kind"])' "$kind.json")"
  check "run $kind.json prints a summary" grep -q "job in" out.txt
done

# --- the same numbers as the CLI subcommands ------------------------------------------------------
run record --seconds 3 --seed 1 --out rec.csv
check "record job = hexapod record (same CSV)" cmp -s rec.csv record/record.csv
check "record job reports its rows" python3 -c '
import json, sys
r = json.load(open("record/result.json"))
sys.exit(r["rows"] != 600 or r["completed"] is not True)'
# Standing up from lying without walking: the spec's start and walk are --start and --no-walk.
printf '{"kind": "record", "seconds": 2, "seed": 3, "start": "lying", "walk": false}\n' >stand.json
run run stand.json --out stand
check "run a standing record job exits 0" test "$rc" -eq 0
run record --seconds 2 --seed 3 --start lying --no-walk --out stand.csv
check "record job with walk=false, start=lying = hexapod record --no-walk --start lying" \
  cmp -s stand.csv stand/record.csv
check "standing record job reports start and walk in its run record" python3 -c '
import json, sys
r = json.load(open("stand/result.json"))["run"]
sys.exit(r["start"] != "lying" or r["walk"] is not False)'

run sweep --kp 1:3:1 --ki 0.5:1:0.5 --seconds 1 --out sw.csv
check "sweep job = hexapod sweep (same CSV)" cmp -s sw.csv sweep/sweep.csv
check "sweep job reports pairs and the best pair" python3 -c '
import json, sys
r = json.load(open("sweep/result.json"))
sys.exit(r["pairs"] != 6 or r["best"]["kp"] not in (1, 2, 3) or r["job"]["spec"]["kd"] != 0.1)'
run run sweep.json --out sweep1 --workers 1
check "sweep job with 1 worker: same CSV" cmp -s sweep/sweep.csv sweep1/sweep.csv

run step-response --kp 6 --ki 9 --kd 0.1 --seconds 2 --csv sr.csv --json sr.json
check "step_response job = hexapod step-response (same CSV)" cmp -s sr.csv \
  step_response/step_response.csv
check "step_response job = hexapod step-response (same JSON)" same_keys sr.json \
  step_response/result.json

run simulate --seconds 2 --seed 1 --terrain boxes:height=0.02,seed=4 \
  --joint leg1.hip1=pid:18,27,0.3 --every 10 --csv sim.csv --metrics sim.json
check "simulate job = hexapod simulate (same CSV)" cmp -s sim.csv simulate/simulate.csv
check "simulate job = hexapod simulate (same metrics and run record)" same_keys sim.json \
  simulate/result.json
check "simulate CSV has 41 rows" test "$(rows simulate/simulate.csv)" -eq 41

run terrain-suite --heights 0,0.02 --seeds 2 --seconds 3 --json suite.json --workers 2
check "terrain_suite job = hexapod terrain-suite (same document)" same_keys suite.json \
  terrain_suite/result.json

run train --data record/record.csv --joint leg1.hip1 --clusters 4 --epochs 30 --seed 1 \
  --out m.json --json t.json
check "train job = hexapod train (same model)" cmp -s m.json train/leg1.hip1.json
check "train job = hexapod train (same curve)" cmp -s m.curve.csv train/leg1.hip1.curve.csv
check "train job = hexapod train (same predictions)" cmp -s m.predictions.csv \
  train/leg1.hip1.predictions.csv
check "train job = hexapod train (same errors)" python3 -c '
import json, sys
a, b = json.load(open("t.json")), json.load(open("train/result.json"))
sys.exit(a["train_mse"] != b["train_mse"] or a["test_mse"] != b["test_mse"]
         or b["joints"]["leg1.hip1"]["model"] != "leg1.hip1.json")'

run study clusters --data record/record.csv --joint leg1.hip1 --clusters 2,4 --seeds 2 \
  --train-rows 200 --epochs 10 --json st.json
check "study job = hexapod study (same results)" python3 -c '
import json, sys
a, b = json.load(open("st.json")), json.load(open("study/result.json"))
sys.exit(a["results"] != b["results"] or a["study"] != b["study"])'

run evolve --problem rastrigin --optimizer de --generations 50 --seeds 1-4 --json ev.json
check "evolve job = hexapod evolve (same runs and summary)" python3 -c '
import json, sys
a, b = json.load(open("ev.json")), json.load(open("evolve/result.json"))
sys.exit(a["runs"] != b["runs"] or a["summary"] != b["summary"])'
check "evolve curves: one row per generation and seed" test "$(rows evolve/evolve.csv)" -eq 200

# Robot evolution: the CLI's defaults for every field the example leaves out.
run evolve --task walk --joints leg1.hip1,leg1.hip2 --seconds 1 --generations 4 --seed 3 \
  --checkpoint-every 2 --out evo_cli
check "evolve task job = hexapod evolve --task (same history)" cmp -s evo_cli/history.csv \
  evolve_walk/history.csv
check "evolve task job = hexapod evolve --task (same models)" cmp -s \
  evo_cli/models/leg1.hip1.json evolve_walk/leg1.hip1.json
check "... every model" cmp -s evo_cli/models/leg1.hip2.json evolve_walk/leg1.hip2.json
check "evolve task job: its result is the CLI's summary.json but for the wall time" python3 -c '
import json, sys
a, b = json.load(open("evo_cli/summary.json")), json.load(open("evolve_walk/result.json"))
del a["wall_s"]
roles = {x["name"]: x["role"] for x in b["job"]["artifacts"]}
want = {"leg1.hip1.json": "model", "leg1.hip2.json": "model", "history.csv": "data",
        "summary.json": "data", "checkpoint.json": "checkpoint"}
sys.exit([k for k in a if a[k] != b.get(k)] or "wall_s" in b
         or any(roles.get(k) != v for k, v in want.items())
         or b["models"] != {"leg1.hip1": "leg1.hip1.json", "leg1.hip2": "leg1.hip2.json"})'
run run evolve_walk.json --out evolve_walk
check "evolve task job into a directory that holds a run: exits 2" test "$rc" -eq 2
check "... and says why" grep -q "checkpoint.json" err.txt
run run evolve_walk.json --out evolve_walk --resume
check "evolve task job --resume of a finished run: exits 0" test "$rc" -eq 0
check "... and the same history" cmp -s evo_cli/history.csv evolve_walk/history.csv
# Ctrl-C, then --resume: the bytes of an uninterrupted run.
python3 -c '
import json
s = json.load(open("evolve_walk.json"))
s.update(generations=100, checkpoint_every=1, stop_at_target=False)
json.dump(s, open("evolve_long.json", "w"))'
run run evolve_long.json --out evolve_long_straight --workers 1
"$HEXAPOD" run evolve_long.json --out evolve_long --workers 1 >out.txt 2>err.txt &
pid=$!
for _ in $(seq 600); do [[ -s evolve_long/checkpoint.json ]] && break; sleep 0.05; done
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
# No summary.json: the evolution itself stopped, not just the job after it.
check "Ctrl-C on an evolve task job: exits 1 with a checkpoint, mid-run" test "$rc" -eq 1 \
  -a -s evolve_long/checkpoint.json -a ! -e evolve_long/summary.json \
  -a ! -e evolve_long/result.json
run run evolve_long.json --out evolve_long --workers 2 --resume
check "... --resume exits 0" test "$rc" -eq 0
check "... and ends with the uninterrupted history" cmp -s evolve_long_straight/history.csv \
  evolve_long/history.csv
check "... and models" cmp -s evolve_long_straight/leg1.hip1.json evolve_long/leg1.hip1.json

run simulate --seconds 2 --joint leg1.hip1=lcnn:train/leg1.hip1.json --metrics simlcnn.json
check "simulate job with an LCNN = hexapod simulate --joint ...=lcnn:" python3 -c '
import json, sys
a, b = json.load(open("simlcnn.json")), json.load(open("simulate_lcnn/result.json"))
sys.exit(a["distance_m"] != b["distance_m"]
         or b["run"]["joints"] != ["leg1.hip1=lcnn:train/leg1.hip1.json"])'

# --- a diverged walk is a result, not a failure --------------------------------------------------
printf '%s\n' '{"kind": "simulate", "seconds": 2, "dt_s": 0.05, "joints": [{"joint": "all",
  "controller": "pid", "gains": {"kp": 1000, "ki": 0, "kd": 50}}]}' >diverge.json
run run diverge.json --out diverge
check "a diverging simulate job exits 0" test "$rc" -eq 0
check "a diverging simulate job says so" grep -q "diverged at" out.txt
check "a diverging simulate job reports the divergence in its result" python3 -c '
import json, sys
r = json.load(open("diverge/result.json"))
sys.exit(r["completed"] is not False or not r["divergence"]["reason"])'
check "a diverging simulate job keeps its recording" test -s diverge/simulate.csv

# --- same spec, same result ----------------------------------------------------------------------
run run simulate.json --out simulate2
check "a second simulate job gives the same result (timing aside)" python3 -c '
import json, sys
a, b = json.load(open("simulate/result.json")), json.load(open("simulate2/result.json"))
del a["timing"], b["timing"]
sys.exit(a != b)'

# --- bad specs: exit 2, the field named, nothing written ------------------------------------------
# bad NAME PATTERN JSON: `hexapod run` on JSON must exit 2, print PATTERN and create no output.
bad() {
  local name=$1 pattern=$2
  printf '%s\n' "$3" >bad.json
  rm -rf bad_out
  run run bad.json --out bad_out
  check "$name: exits 2" test "$rc" -eq 2
  check "$name: stderr names the problem ($pattern)" grep -Eq -- "$pattern" err.txt
  check "$name: writes nothing" test ! -e bad_out
}
bad "a zero grid step" '/kp/step' '{"kind": "sweep", "kp": {"start": 1, "stop": 3, "step": 0}}'
bad "an unknown key" "'kpp'" '{"kind": "sweep", "kpp": 1}'
bad "negative seconds" '/seconds' '{"kind": "simulate", "seconds": -1}'
bad "a string for a number" '/seconds.*type' '{"kind": "simulate", "seconds": "2"}'
bad "an unknown kind" '/kind' '{"kind": "dance"}'
bad "no kind" "'kind'" '{"seconds": 2}'
bad "not JSON" 'bad\.json' '{"kind": "sweep",'
bad "a reversed grid" 'kp.*below start' \
  '{"kind": "sweep", "kp": {"start": 3, "stop": 1, "step": 1}}'
bad "an unknown joint" '/joints/0/joint' \
  '{"kind": "simulate", "joints": [{"joint": "leg9.hip1", "controller": "pid",
    "gains": {"kp": 1, "ki": 1, "kd": 1}}]}'
bad "pid without gains" '/joints/0.*gains' \
  '{"kind": "simulate", "joints": [{"joint": "leg1.hip1", "controller": "pid"}]}'
bad "a missing data file" 'data/0.*missing\.csv' \
  '{"kind": "train", "data": ["missing.csv"], "joint": "leg1.hip1"}'
printf '{"format": "hexapod-lcnn-model", "version": 1,' >corrupt.json
bad "a corrupt model" 'joints/0/model.*corrupt\.json' \
  '{"kind": "simulate", "joints": [{"joint": "leg1.hip1", "controller": "lcnn",
    "model": "corrupt.json"}]}'
bad "a server reference offline" 'model:abc.*server' \
  '{"kind": "simulate", "joints": [{"joint": "all", "controller": "lcnn", "model": "model:abc"}]}'
bad "reversed evolve seeds" 'seeds' \
  '{"kind": "evolve", "problem": "rastrigin", "seeds": {"first": 5, "last": 1}}'
bad "an evolve task with negative seconds" '/seconds' \
  '{"kind": "evolve", "task": "walk", "seconds": -1}'
bad "an evolve task and a problem" 'problem' \
  '{"kind": "evolve", "task": "walk", "problem": "rastrigin"}'
bad "an evolve task with a model for a joint it does not evolve" 'init/0.*not an evolved joint' \
  '{"kind": "evolve", "task": "stand", "joints": "leg2.knee", "init": ["train/leg1.hip1.json"]}'
bad "a study asking for more rows than the data has" 'training rows' \
  '{"kind": "study", "study": "trainsize", "data": "record/record.csv", "sizes": [100000],
    "seeds": 1, "epochs": 1}'

# --- Ctrl-C cancels -------------------------------------------------------------------------------
# The default sweep (10 201 pairs of 6 s) takes minutes; it is interrupted long before the end.
printf '{"kind": "sweep"}\n' >long.json
"$HEXAPOD" run long.json --out long --workers 1 >out.txt 2>err.txt &
pid=$!
for _ in $(seq 100); do [[ -d long ]] && break; sleep 0.1; done
sleep 0.5
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
check "Ctrl-C: exits 1" test "$rc" -eq 1
check "Ctrl-C: says it was cancelled" grep -q cancelled err.txt
check "Ctrl-C: no result.json" test ! -e long/result.json

finish
