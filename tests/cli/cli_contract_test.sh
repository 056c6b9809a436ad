#!/usr/bin/env bash
# The hexapod CLI as a user runs it: help and version, a short walk with its CSV and metrics,
# reproducibility, and bad input (exit 2, a message naming the problem, no output file).
# Usage: HEXAPOD=path/to/hexapod bash tests/cli/cli_contract_test.sh
set -euo pipefail

. "$(dirname "$0")/lib.sh"

# --- help and version -----------------------------------------------------------------------------
run --help
check "--help exits 0" test "$rc" -eq 0
check "--help lists simulate" grep -q '^ *simulate ' out.txt
check "--help lists bench" grep -q '^ *bench ' out.txt
run --version
check "--version exits 0" test "$rc" -eq 0
check "--version prints a version" grep -Eq '[0-9]+\.[0-9]+\.[0-9]+' out.txt

# --- a short walk ---------------------------------------------------------------------------------
cols=(t_s body_x_m body_y_m body_z_m body_roll_deg body_pitch_deg body_yaw_deg com_x_m com_y_m
      com_z_m)
for i in 0 1 2 3 4 5; do
  for j in hip1 hip2 knee; do
    cols+=("leg${i}_${j}_angle_deg" "leg${i}_${j}_target_deg" "leg${i}_${j}_torque_nm")
  done
done
for i in 0 1 2 3 4 5; do
  cols+=("leg${i}_fx_n" "leg${i}_fy_n" "leg${i}_fz_n" "leg${i}_contact" "leg${i}_phase")
done
expected_header=$(IFS=,; echo "${cols[*]}")

run simulate --seconds 2 --csv a.csv --metrics a.json
check "simulate --seconds 2 exits 0" test "$rc" -eq 0
check "simulate prints the metrics table" grep -q 'Gait metrics' out.txt
check "metrics table has speed" grep -Eq '^ *speed +-?[0-9]' out.txt
check "simulate writes the CSV" test -f a.csv
check "simulate writes the metrics JSON" test -f a.json
check "no .partial files after a completed run" test ! -e a.csv.partial -a ! -e a.json.partial
check "CSV header is the documented columns" test "$(head -n 1 a.csv)" = "$expected_header"
check "CSV has 401 data rows" test "$(rows a.csv)" -eq 401
check "every CSV row has ${#cols[@]} fields" \
  awk -F, -v n="${#cols[@]}" 'NF != n { exit 1 }' a.csv
# shellcheck disable=SC2016  # awk's own $1
check "CSV starts at t = 0 and ends at t = 2" \
  awk -F, 'NR == 2 && $1 != 0 { exit 1 } END { if ($1 < 1.999 || $1 > 2.001) exit 1 }' a.csv
phase_cols=$(head -n 1 a.csv | tr , '\n' | grep -n '_phase$' | cut -d: -f1 | paste -sd,)
cut -d, -f"$phase_cols" a.csv | tail -n +2 | tr , '\n' | sort -u >phases.txt
check "phase values are only stance/swing" test "$(paste -sd, phases.txt)" = "stance,swing"
check "metrics JSON has the required keys" python3 -c '
import json, math, sys
m = json.load(open(sys.argv[1]))
keys = """duration_s distance_m speed_m_per_min lateral_drift_m_per_m heading_change_deg
  cycle_period_s cycle_period_cv touchdown_spread_s time_to_stable_s min_body_height_m
  mean_body_height_m body_height_std_m max_tilt_deg fell mean_abs_torque_nm energy_j_per_m
  stance_load_n""".split()
missing = [k for k in keys if k not in m]
if missing: sys.exit("missing keys: %s" % missing)
if not (isinstance(m["stance_load_n"], list) and len(m["stance_load_n"]) == 6):
  sys.exit("stance_load_n is not an array of 6")
if not isinstance(m["fell"], bool): sys.exit("fell is not a boolean")
if abs(m["duration_s"] - 2.0) > 1e-6: sys.exit("duration_s is %r" % m["duration_s"])
' a.json

run simulate --seconds 2 --csv b.csv
check "second identical run exits 0" test "$rc" -eq 0
check "second identical run gives a byte-identical CSV" cmp -s a.csv b.csv

run simulate --seconds 2 --every 10 --csv every.csv
check "--every 10 exits 0" test "$rc" -eq 0
check "--every 10 gives 41 rows" test "$(rows every.csv)" -eq 41

run simulate --seconds 2 --solver quick --csv quick.csv --metrics quick.json
check "--solver quick exits 0" test "$rc" -eq 0
check "--solver quick writes its outputs" test -f quick.csv -a -f quick.json

run simulate --preset study --seconds 3 --metrics study.json
check "--preset study exits 0 or 3" test "$rc" -eq 0 -o "$rc" -eq 3
if [[ $rc -eq 0 ]]; then
  check "--preset study writes the metrics JSON" test -f study.json
else
  check "--preset study says it diverged" grep -q 'diverged' err.txt
fi

run simulate --start lying --no-walk --seconds 2
check "--start lying --no-walk exits 0" test "$rc" -eq 0

# Standing, no foot carries 100 N: with that threshold none ever counts as in contact.
run simulate --seconds 1 --no-walk --contact-threshold 100 --csv thr.csv --metrics thr.json
check "--contact-threshold exits 0" test "$rc" -eq 0
check "--contact-threshold 100: no contact in any row" python3 -c '
import csv, sys
rows = list(csv.DictReader(open("thr.csv")))
sys.exit(any(r["leg%d_contact" % i] != "0" for r in rows for i in range(6)))'
check "--contact-threshold is in the run record" python3 -c '
import json, sys
sys.exit(json.load(open("thr.json"))["run"]["physics"]["contact_threshold_n"] != 100)'

# --- sweep and step response ---------------------------------------------------------------------
run sweep --kp 1:3:1 --ki 0.5:1:0.5 --seconds 1 --out sw1.csv --workers 1
check "sweep exits 0" test "$rc" -eq 0
check "sweep CSV header" test "$(head -n 1 sw1.csv)" = "kp,ki,kd,sum_sq_error,time_to_target_s"
check "sweep CSV has 3 x 2 rows" test "$(rows sw1.csv)" -eq 6
check "sweep rows in grid order (Kp outer, Ki inner)" \
  test "$(cut -d, -f1,2 sw1.csv | tail -n +2 | paste -sd' ')" = "1,0.5 1,1 2,0.5 2,1 3,0.5 3,1"
run sweep --kp 1:3:1 --ki 0.5:1:0.5 --seconds 1 --out sw2.csv --workers 2
check "sweep with 2 workers gives the same CSV" cmp -s sw1.csv sw2.csv
run sweep --kp 1:3:1 --ki 0.5:1:0.5 --seconds 1 --out sw3.csv --picture sw.png
check "sweep draws a PNG heat map" test "$(head -c 4 sw.png | tail -c 3)" = "PNG"
run sweep --kp 1:3:1 --ki 0.5:1:0.5 --seconds 1 --out sw4.csv --picture no/such/dir/sw.png
check "an unwritable picture exits 1" test "$rc" -eq 1
check "an unwritable picture still leaves the CSV" cmp -s sw1.csv sw4.csv
check "an unwritable picture says so" grep -q "no picture" err.txt
check "an unwritable picture sends no image to stdout" test "$(wc -c <out.txt)" -lt 2000
for args in "--kp 3:1:1" "--kp 1:3:0" "--ki 1:2" "--kp x:2:1" "--kd -1" "--seconds 0"; do
  rm -f bad.csv bad.csv.partial
  # shellcheck disable=SC2086
  run sweep $args --out bad.csv
  check "sweep $args: exits 2" test "$rc" -eq 2
  check "sweep $args: writes nothing" test ! -e bad.csv -a ! -e bad.csv.partial
done

run step-response --kp 6 --ki 9 --kd 0.1 --csv sr.csv --json sr.json --picture sr.png
check "step-response exits 0" test "$rc" -eq 0
check "step-response CSV header" test "$(head -n 1 sr.csv)" = "t_s,angle_deg,torque_nm,p_nm,i_nm,d_nm"
check "step-response CSV has 6 s of steps" test "$(rows sr.csv)" -eq 1201
check "step-response JSON has the summary keys" python3 -c '
import json, sys
d = json.load(open("sr.json"))
need = ["time_to_target_s", "overshoot_deg", "overshoot_count", "settling_time_s", "sum_sq_error"]
sys.exit(any(k not in d for k in need) or d["run"]["gains"]["kp"] != 6)'
check "step-response draws a PNG" test "$(head -c 4 sr.png | tail -c 3)" = "PNG"
run step-response --kp -6 --csv bad.csv
check "step-response with a negative gain exits 2" test "$rc" -eq 2
check "step-response names the bad gain" grep -q "kp" err.txt

# --- LCNN: record, train, walk with it, compare, study -------------------------------------------
run record --seconds 3 --out rec.csv
check "record exits 0" test "$rc" -eq 0
check "record writes 600 rows" test "$(rows rec.csv)" -eq 600
check "record columns: t_s, then 10 per joint" python3 -c '
import sys
h = open("rec.csv").readline().strip().split(",")
want = ["t_s"] + ["leg%d_%s_%s" % (l, j, c) for l in range(6) for j in ("hip1", "hip2", "knee")
                  for c in ["in%d" % i for i in range(9)] + ["torque_nm"]]
sys.exit(h != want)'
# --no-walk holds the stance: every Hip-1 stays within a few degrees (the walk strokes it ±20°).
run record --seconds 3 --no-walk --out rec_stand.csv
check "record --no-walk exits 0 with 600 rows" test "$rc" -eq 0 -a "$(rows rec_stand.csv)" -eq 600
check "record --no-walk: the robot stands (Hip-1 spans < 5°), the walk strokes it (> 20°)" \
  python3 -c '
import csv, sys
def spans(f):
    r = list(csv.DictReader(open(f)))
    return [max(a) - min(a) for a in
            ([float(x["leg%d_hip1_in0" % l]) for x in r] for l in range(6))]
sys.exit(not (max(spans("rec_stand.csv")) < 5 and min(spans("rec.csv")) > 20))'
# --start lying: the robot stands up from the ground first, through states a stand never visits.
run record --seconds 3 --no-walk --start lying --out rec_lying.csv
check "record --start lying exits 0 with 600 rows" test "$rc" -eq 0 -a "$(rows rec_lying.csv)" -eq 600
check "record --start lying starts off the stance pose and sweeps the joints through it" \
  python3 -c '
import csv, sys
s, l = (list(csv.DictReader(open(f))) for f in ("rec_stand.csv", "rec_lying.csv"))
# The knee (in2) starts > 30° from the standing start; Hip-2 sweeps > 20° more than standing.
far = all(abs(float(l[0]["leg%d_hip1_in2" % g]) - float(s[0]["leg%d_hip1_in2" % g])) > 30
          for g in range(6))
span = lambda r, g: max(float(x["leg%d_hip1_in1" % g]) for x in r) - min(
    float(x["leg%d_hip1_in1" % g]) for x in r)
sys.exit(not (far and all(span(l, g) > span(s, g) + 20 for g in range(6))))'
run record --seconds 1 --start sitting --out bad.csv
check "record --start sitting exits 2 and writes nothing" test "$rc" -eq 2 -a ! -e bad.csv
run train --data rec.csv --joint leg1.hip1 --clusters 4 --epochs 30 --out m.json --json t.json \
  --picture t.png
check "train exits 0" test "$rc" -eq 0
check "train writes a model, its curve and a picture" test -s m.json -a -s m.curve.csv -a -s t.png
check "train summary has train_mse and test_mse" python3 -c '
import json, sys
d = json.load(open("t.json"))
sys.exit(not (d["train_mse"] >= 0 and d["test_mse"] >= 0))'
check "model provenance records the data hash" python3 -c '
import hashlib, json, sys
m = json.load(open("m.json"))
sys.exit(m["provenance"]["data_sha256"] != hashlib.sha256(open("rec.csv", "rb").read()).hexdigest())'
check "training curve has one row per epoch" test "$(rows m.curve.csv)" -eq 30
check "predictions: one (PID, LCNN) torque pair per test row" python3 -c '
import csv, json, sys
rows = list(csv.DictReader(open("m.predictions.csv")))
t = json.load(open("t.json"))["joints"]["leg1.hip1"]
ok = len(rows) == t["test_rows"] > 0 and t["predictions_rows"] == "test"
ok = ok and all(float(r["pid_torque_nm"]) == float(r["pid_torque_nm"]) for r in rows)
ok = ok and len({r["lcnn_torque_nm"] for r in rows}) > 1  # a model, not a constant
sys.exit(not ok)'
run simulate --seconds 2 --joint leg1.hip1=lcnn:m.json
check "simulate with an LCNN joint runs (exit 0, or 3 if it blows up)" test "$rc" -eq 0 -o "$rc" -eq 3
run compare --joint leg1.hip1=lcnn:m.json --seconds 2 --json cmp.json
check "compare exits 0" test "$rc" -eq 0
check "compare reports angle, torque and foot Fz for the joint" python3 -c '
import json, sys
d = json.load(open("cmp.json"))
j = d["joints"]["leg1.hip1"]
sys.exit(any(k not in j[s] for s in ("angle", "torque", "foot_fz")
             for k in ("correlation", "rms_difference", "phase_lag_s"))
         or "distance_m" not in d["baseline"] or "distance_m" not in d["swapped"])'
run study clusters --data rec.csv --joint leg1.hip1 --clusters 2,4 --seeds 2 --train-rows 200 \
  --epochs 10 --json st.json
check "study clusters exits 0" test "$rc" -eq 0
check "study clusters gives mean and std per setting" python3 -c '
import json, sys
r = json.load(open("st.json"))["results"]
sys.exit([x["clusters"] for x in r] != [2, 4] or any(
    k not in x for x in r for k in ("train_mse_mean", "train_mse_std", "test_mse_mean", "test_mse_std")))'
printf '{"format": "hexapod-lcnn-model", "version": 1,' >corrupt.json
run simulate --seconds 1 --joint leg1.hip1=lcnn:corrupt.json
check "a corrupt model file exits 2" test "$rc" -eq 2
check "a corrupt model file is named" grep -q "corrupt.json" err.txt
run train --data missing.csv --joint leg1.hip1 --out x.json
check "train on a missing file exits 2" test "$rc" -eq 2
run train --data rec.csv --joint leg1.ankle --out x.json
check "train on an unknown joint exits 2" test "$rc" -eq 2
run study trainsize --data rec.csv --sizes 100000 --seeds 1 --epochs 1
check "study with more rows than the data exits 2" test "$rc" -eq 2

# --- bench -------------------------------------------------------------------------------------
run bench --seconds 0.5 --lcnn-epochs 5 --server-sessions 2 --frame-sessions 1 --server-seconds 1 \
  --evolve-walks 2 --json
check "bench exits 0" test "$rc" -eq 0
check "bench JSON has an evolve entry: 20 s walks per second on 1 and 2 workers" python3 -c '
import json, sys
e = json.load(open("out.txt"))["evolve"]
sys.exit(e["walks"] != 2 or not e["walks_per_s_1_worker"] > 0 or not e["walks_per_s_2_workers"] > 0
         or abs(e["speedup_2_workers"] - e["walks_per_s_2_workers"] / e["walks_per_s_1_worker"]) > 1e-9)'
check "bench JSON has per-solver figures, an lcnn and a server entry" python3 -c '
import json, sys
d = json.load(open("out.txt"))
need = ("physics_us", "full_us", "realtime_factor")
s = d["server"]
sys.exit(any(k not in d["solvers"][s] for s in ("step", "quick") for k in need)
         or not d["lcnn"]["forward_ns"] > 0 or d["lcnn"]["train_epochs"] != 5
         or s["client_errors"] != 0 or len(s["per_session"]) != 2
         or not 0.5 < s["sim_clock_ratio_min"] <= s["sim_clock_ratio_max"] < 1.5
         or not s["latency_ms_p95"] > 0 or not s["rss_all_sessions_mb"] > 0)'

# --- evolve on Rastrigin ------------------------------------------------------------------------
run evolve --problem rastrigin --optimizer de --generations 50 --seeds 1-4 --json ev.json \
  --picture ev.png
check "evolve exits 0" test "$rc" -eq 0
check "evolve JSON: per-seed best, location, evaluations and a summary" python3 -c '
import json, sys
d = json.load(open("ev.json"))
runs = d["runs"]
sys.exit(len(runs) != 4 or any(k not in r for r in runs for k in ("best", "location", "evaluations"))
         or any(k not in d["summary"] for k in ("median", "q1", "q3", "fraction_below")))'
check "evolve draws a PNG" test "$(head -c 4 ev.png | tail -c 3)" = "PNG"
run evolve --problem rastrigin --seeds 5-1
check "evolve with reversed seeds exits 2" test "$rc" -eq 2

# --- evolve LCNN controllers of the robot (tiny: 3 joints, 0.2 s per evaluation) ------------------
evo=(evolve --task stand --controller lcnn --joints leg1.hip1,leg1.hip2,leg4.knee --seconds 0.2
     --no-stop)
run "${evo[@]}" --optimizer study-ga --generations 4 --seed 3 --out evo4
check "evolve --task stand exits 0" test "$rc" -eq 0
check "evolve writes a model per joint, history, summary and a picture" \
  test -s evo4/models/leg1.hip1.json -a -s evo4/models/leg4.knee.json -a -s evo4/history.csv \
  -a -s evo4/summary.json -a -s evo4/history.png
check "history.csv: header and one row per generation" python3 -c '
import csv, sys
rows = list(csv.reader(open("evo4/history.csv")))
want = ["generation", "best", "mean", "evaluations", "best_distance_m", "best_fell",
        "leg1.hip1", "leg1.hip2", "leg4.knee"]
sys.exit(rows[0] != want or [r[0] for r in rows[1:]] != ["1", "2", "3", "4"])'
check "summary.json has the documented keys" python3 -c '
import json, sys
d = json.load(open("evo4/summary.json"))
need = "best_fitness distance_m evaluations wall_s seed spec joint_fitness reached_target fell".split()
sys.exit([k for k in need if k not in d] or d["seed"] != 3 or d["evaluations"] != 5)'
check "an evolved model records its evolution" python3 -c '
import json, sys
m = json.load(open("evo4/models/leg1.hip2.json"))
sys.exit(m["format"] != "hexapod-lcnn-model" or m["evolution"]["seed"] != 3
         or m["evolution"]["generations"] != 4 or "fitness" not in m["evolution"])'
run simulate --seconds 0.5 --no-walk --joint leg1.hip2=lcnn:evo4/models/leg1.hip2.json
check "an evolved model drives a joint in simulate (exit 0, or 3 if it blows up)" \
  test "$rc" -eq 0 -o "$rc" -eq 3
run "${evo[@]}" --optimizer study-ga --generations 2 --seed 3 --out evo2
check "a 2-generation run exits 0" test "$rc" -eq 0
run evolve --resume evo2 --generations 4
check "--resume to 4 generations exits 0" test "$rc" -eq 0
check "2 + resume to 4 gives the same history as 4 straight" cmp -s evo2/history.csv evo4/history.csv
check "... and the same models" cmp -s evo2/models/leg1.hip1.json evo4/models/leg1.hip1.json
run "${evo[@]}" --optimizer de --population 4 --generations 2 --workers 1 --out de1
run "${evo[@]}" --optimizer de --population 4 --generations 2 --workers 2 --out de2
check "de with 1 and 2 workers gives the same history" cmp -s de1/history.csv de2/history.csv
run "${evo[@]}" --optimizer cmaes --generations 2 --out cm
check "evolve --optimizer cmaes exits 0" test "$rc" -eq 0
run evolve --task walk --joints leg1.hip1,leg1.hip2 --seconds 0.6 --generations 2 --no-stop \
  --out walk
check "evolve --task walk exits 0" test "$rc" -eq 0
run evolve --task walk --joints leg1.hip1,leg1.hip2 --seconds 0.6 --generations 2 --no-stop \
  --walk-fitness upright --out walk_up
check "evolve --walk-fitness upright: best fitness = distance before a fall x time share" \
  python3 -c '
import json, sys
d = json.load(open("walk_up/summary.json"))
t = d["best_trial"]
want = t["upright_distance_m"] * t["upright_s"] / t["seconds_run"]
sys.exit(not (d["spec"]["walk_fitness"] == "upright" and abs(d["best_fitness"] - want) < 1e-12))'
# Ctrl-C: a checkpoint, exit 1, a message saying how to resume.
"$HEXAPOD" "${evo[@]}" --generations 1000000 --checkpoint-every 1 --out intr >out.txt 2>err.txt &
pid=$!
for _ in $(seq 1 600); do [[ -s intr/checkpoint.json ]] && break; sleep 0.1; done
kill -INT "$pid"
rc=0
wait "$pid" || rc=$?
check "Ctrl-C exits 1" test "$rc" -eq 1
check "Ctrl-C says how to resume" grep -q "resume with: hexapod evolve --resume intr" err.txt
check "Ctrl-C leaves a checkpoint and no final outputs" test -s intr/checkpoint.json -a ! -e intr/summary.json
run evolve --resume intr --generations 1
check "resuming to fewer generations than done exits 2" test "$rc" -eq 2
# bad_evolve NAME PATTERN ARGS...: exit 2, a message naming the problem, no output directory.
bad_evolve() {
  local name=$1 pattern=$2
  shift 2
  rm -rf badevo
  run evolve "$@"
  check "$name: exits 2" test "$rc" -eq 2
  check "$name: stderr names the problem ($pattern)" grep -Eq -- "$pattern" err.txt
  check "$name: writes nothing" test ! -e badevo
}
bad_evolve "unknown task" "task" --task fly --out badevo
bad_evolve "non-LCNN controller" "controller" --task stand --controller pid --out badevo
bad_evolve "no --out" "--out" --task stand
bad_evolve "unknown joint" "leg9" --task stand --joints leg9.hip1 --out badevo
bad_evolve "missing --init directory" "nowhere" --task stand --init nowhere --out badevo
bad_evolve "unknown walking fitness" "walk-fitness" --task walk --walk-fitness speed --out badevo
bad_evolve "--init without the joint's model" "no model for leg1.hip1" --task stand \
  --joints leg1.hip1 --init evo4 --out badevo
bad_evolve "resume without a checkpoint" "checkpoint" --resume badevo
bad_evolve "zero generations" "generations" --task stand --generations 0 --out badevo
run "${evo[@]}" --generations 1 --out evo4
check "an output directory that holds a run exits 2" test "$rc" -eq 2
check "... and says to resume" grep -q -- "--resume evo4" err.txt

# --- bad input: exit 2, a message naming the problem, no output -----------------------------------
echo 'this is not json' >not_json.json
echo '{"stance_strat": [20, 20, 20]}' >unknown_key.json
echo '{"stance_start": {"hip1_deg": "twenty", "hip2_deg": 20, "knee_deg": 20}}' >not_number.json
# bad NAME PATTERN ARGS...: `simulate ARGS` must exit 2, print PATTERN on stderr and write nothing.
bad() {
  local name=$1 pattern=$2
  shift 2
  rm -f out.csv out.csv.partial out.json out.json.partial
  run simulate --csv out.csv --metrics out.json "$@"
  check "$name: exits 2" test "$rc" -eq 2
  check "$name: stderr names the problem ($pattern)" grep -Eq -- "$pattern" err.txt
  check "$name: writes no output file" \
    test ! -e out.csv -a ! -e out.csv.partial -a ! -e out.json -a ! -e out.json.partial
}
bad "unknown joint" 'leg9\.hip1' --seconds 1 --joint leg9.hip1=pid:1,2,3
bad "bad gains" "'x'" --seconds 1 --joint leg1.hip1=pid:1,x,3
bad "unknown controller kind" 'magic' --seconds 1 --joint all=magic:1
bad "negative seconds" 'seconds' --seconds -1
bad "unknown preset" 'nope' --seconds 1 --preset nope
bad "unknown solver" 'solver' --seconds 1 --solver nope
bad "negative contact threshold" 'contact-threshold' --seconds 1 --contact-threshold -1
bad "gait file that is not JSON" 'not_json\.json.*JSON' --seconds 1 --gait not_json.json
bad "gait file with an unknown key" 'stance_strat' --seconds 1 --gait unknown_key.json
bad "gait file with a non-numeric angle" 'stance_start\.hip1_deg' \
  --seconds 1 --gait not_number.json
bad "gait file that does not exist" 'missing\.json' --seconds 1 --gait missing.json

# --- terrain ---------------------------------------------------------------------------------------
run simulate --seconds 3 --terrain boxes:height=0.03,seed=4 --metrics terrain.json
check "simulate --terrain boxes exits 0" test "$rc" -eq 0
check "simulate --terrain prints the metrics table" grep -q 'Gait metrics' out.txt
check "the terrain is in the run record" python3 -c '
import json, sys
sys.exit(json.load(open("terrain.json"))["run"]["terrain"] != "boxes:height=0.03,seed=4,density=2,size=0.2")'
run simulate --seconds 1 --terrain heightfield:height=0.03,seed=4
check "simulate --terrain heightfield exits 0" test "$rc" -eq 0
run simulate --seconds 1 --terrain slope:deg=-5
check "simulate --terrain slope exits 0" test "$rc" -eq 0
bad "unknown terrain kind" "unknown kind 'hills'" --seconds 1 --terrain hills:height=0.03
bad "negative terrain height" 'height must be positive' --seconds 1 --terrain boxes:height=-0.01
bad "unknown terrain key" "unknown key 'hieght'" --seconds 1 --terrain boxes:hieght=0.03
bad "too steep a slope" 'slope deg' --seconds 1 --terrain slope:deg=40

run terrain-suite --heights 0,0.02 --seeds 2 --seconds 3 --workers 2 --json s.json
check "terrain-suite exits 0" test "$rc" -eq 0
check "terrain-suite prints its table" grep -Eq '^ +0\.020 +2 ' out.txt
check "terrain-suite writes the documented keys" python3 -c '
import json, sys
d = json.load(open("s.json"))
top = "kind terrain heights_m seeds first_seed seconds pass_fraction flat flat_distance_m pass_distance_m summary walks run".split()
summary = "height_m walks passed falls pass_rate median_speed_m_per_min median_heading_change_deg median_abs_heading_change_deg".split()
walk = "height_m seed passed fell fall_time_s diverged divergence distance_m speed_m_per_min heading_change_deg lateral_drift_m_per_m max_tilt_deg min_body_height_m mean_body_height_m cycle_period_s".split()
missing = [k for k in top if k not in d]
missing += ["summary." + k for s in d["summary"] for k in summary if k not in s]
missing += ["walks." + k for w in d["walks"] + [d["flat"]] for k in walk if k not in w]
if missing: sys.exit("missing keys: %s" % sorted(set(missing)))
if [s["height_m"] for s in d["summary"]] != [0, 0.02]: sys.exit("summary heights")
if len(d["walks"]) != 4: sys.exit("expected 4 walks, got %d" % len(d["walks"]))'
check "no .partial file after the suite" test ! -e s.json.partial
# bad_suite NAME PATTERN ARGS...: `terrain-suite ARGS` must exit 2, name the problem, write nothing.
bad_suite() {
  local name=$1 pattern=$2
  shift 2
  rm -f bad.json bad.json.partial
  run terrain-suite --seeds 1 --seconds 1 --json bad.json "$@"
  check "$name: exits 2" test "$rc" -eq 2
  check "$name: stderr names the problem ($pattern)" grep -Eq -- "$pattern" err.txt
  check "$name: writes no output file" test ! -e bad.json -a ! -e bad.json.partial
}
bad_suite "negative suite height" 'heights.*negative' --heights 0,-0.01
bad_suite "empty suite heights" 'heights' --heights ''
bad_suite "non-numeric suite height" "'x' is not a number" --heights 0,x
bad_suite "too tall suite height" 'height must be in' --heights 2

# --- render: JPEG frames and a PNG still of a walk (docs/render.md) --------------------------------
run render --seconds 0.5 --fps 10 --size 160x120 --quality 70 --out frames
check "render exits 0" test "$rc" -eq 0
check "render writes 5 numbered frames" test "$(ls frames | grep -c '^frame_[0-9]\{5\}\.jpg$')" -eq 5
check "render writes frame_00000.jpg to frame_00004.jpg" test -s frames/frame_00004.jpg
check "render writes still.png" test -s frames/still.png
check "render leaves no .partial file" test -z "$(ls frames | grep partial || true)"
check "frames are 160x120 JPEGs, the still a 160x120 PNG" python3 -c '
import struct, sys
def jpeg_size(path):
    b = open(path, "rb").read()
    if b[:2] != b"\xff\xd8": sys.exit(path + ": no JPEG SOI")
    i = 2
    while i < len(b):
        marker, length = b[i + 1], struct.unpack(">H", b[i + 2:i + 4])[0]
        if marker in (0xc0, 0xc1, 0xc2):
            h, w = struct.unpack(">HH", b[i + 5:i + 9])
            return w, h
        i += 2 + length
    sys.exit(path + ": no SOF")
for k in range(5):
    if jpeg_size("frames/frame_%05d.jpg" % k) != (160, 120): sys.exit("frame %d size" % k)
p = open("frames/still.png", "rb").read()
if p[:8] != b"\x89PNG\r\n\x1a\n" or struct.unpack(">II", p[16:24]) != (160, 120):
    sys.exit("still.png is not a 160x120 PNG")'
run render --seconds 0.2 --fps 5 --size 64x48 --camera orbit:az=30,el=40,dist=4 --ghost \
  --terrain boxes:height=0.03,seed=2 --joint leg1.hip1=pid:18,27,0.3 --out frames2
check "render with orbit camera, ghost and terrain exits 0" test "$rc" -eq 0
check "render with orbit camera writes its frames" test -s frames2/frame_00000.jpg
# bad_render NAME PATTERN ARGS...: `render ARGS --out bad_frames` must exit 2, name the problem
# and create nothing.
bad_render() {
  local name=$1 pattern=$2
  shift 2
  rm -rf bad_frames
  run render --seconds 0.1 --out bad_frames "$@"
  check "$name: exits 2" test "$rc" -eq 2
  check "$name: stderr names the problem ($pattern)" grep -Eq -- "$pattern" err.txt
  check "$name: creates nothing" test ! -e bad_frames
}
bad_render "frame size too wide" '2000x100.*1280' --size 2000x100
bad_render "frame size not WxH" 'WIDTHxHEIGHT' --size big
bad_render "unknown camera" 'unknown camera' --camera sideways
bad_render "camera key of another mode" 'unknown item' --camera top:az=3
bad_render "JPEG quality 0" 'quality' --quality 0
bad_render "fps above 60" 'fps' --fps 61
bad_render "unknown terrain" 'nope' --terrain nope
bad_render "unknown joint" 'leg9' --joint leg9.hip1=pid:1,2,3
touch not_a_dir
run render --seconds 0.1 --out not_a_dir
check "render --out on a file exits 2" test "$rc" -eq 2
check "render --out on a file names it" grep -q 'not a directory' err.txt
run bench --seconds 0.1 --solver step --lcnn-epochs 0 --server-sessions 0 --render-frames 5 \
  --evolve-walks 0 --json
check "bench --render-frames exits 0" test "$rc" -eq 0
check "bench JSON has a render entry" python3 -c '
import json, sys
r = json.load(open("out.txt"))["render"]
sys.exit(r["size"] != "640x480" or r["frames"] != 5 or r["quality"] != 80
         or not 0 < r["render_ms"]["mean"] <= r["render_ms"]["p95"]
         or not 0 < r["encode_ms"]["mean"] <= r["encode_ms"]["p95"]
         or not r["first_frame_ms"] > 0 or not r["jpeg_bytes"]["mean"] > 1000
         or not r["png_bytes"] > 1000)'

finish
