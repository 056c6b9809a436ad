#!/usr/bin/env bash
# Makes the all-LCNN walking robot that tests/testdata/evolved_walk/ holds: 18 joints, each on
# its own 6-input, 16-cluster LCNN, walking a 20 s flat-ground trial without a fall, more than
# half as far as the default PID gait.
#   0. record the default PID walk (20 s, 4,000 rows) and train all 18 joints on it (imitation:
#      on their own these networks fall at once);
#   1. the study's GA (one population per joint), its two starting genotypes per joint the
#      evolved standing robot (tests/testdata/evolved_stand, docs/experiments/evolve_stand.sh)
#      and the imitation networks; 800 generations of one 20 s robot each, scored by the
#      upright walking fitness (distance before the first fall × the share of the run before
#      it, every joint's fitness scaled the same way); the best robot's networks are the result.
#      Seeds 1, 2 and 3 all reach the goal (2.09, 5.92 and 5.09 m); seed 2's robot is the one
#      that also walks on without a fall for 40 s (docs/evolution.md).
# Everything is seeded and the solver is ODE's exact dWorldStep: the same build gives the same
# files. ≈ 10 min on the shared 2-core machine (docs/evolution.md).
# Usage: docs/experiments/evolve_walk.sh [HEXAPOD] [OUT_DIR] [STAND_MODELS_DIR]
#   then: cp OUT_DIR/evolve/models/*.json tests/testdata/evolved_walk/
set -euo pipefail
hexapod=${1:-build/server/hexapod}
out=${2:-out/evolve_walk}
stand=${3:-tests/testdata/evolved_stand}
mkdir -p "$out"

"$hexapod" record --seconds 20 --out "$out/pid_walk.csv"
"$hexapod" train --data "$out/pid_walk.csv" --joint all --inputs 6 --clusters 16 --epochs 1000 \
  --seed 1 --workers 2 --out "$out/imitation" --json "$out/imitation.json"

"$hexapod" evolve --task walk --walk-fitness upright --controller lcnn --joints all \
  --optimizer study-ga --init "$stand" --init "$out/imitation" --generations 800 --no-stop \
  --seconds 20 --seed 2 --workers 2 --out "$out/evolve" --picture "$out/evolve.png"
python3 - "$out/evolve/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
t = d["best_trial"]
print("best robot: %.3f m in %.0f s (PID walk %.3f m), fell %s, target reached %s"
      % (t["distance_m"], t["seconds_run"], d["pid_reference"]["distance_m"], t["fell"],
         d["reached_target"]))
PY
