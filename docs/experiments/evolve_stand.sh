#!/usr/bin/env bash
# Makes the all-LCNN standing robot that tests/testdata/evolved_stand/ holds: 18 joints, each on
# its own 6-input, 16-cluster LCNN, standing 5 s with every joint's standing fitness ≥ 0.9.
#   0. record the PID standing up from lying (10 s) and standing in place (5 s);
#   1. train all 18 joints on that (round 0: imitation; this robot falls at once);
#   2. DAgger: stand with the round-0 networks driving — all 18, from standing and from lying,
#      then only the Hip-1s, only the Hip-2s, only the knees — while the PIDs label every state,
#      and train again on all seven recordings (round 1: this robot already stands);
#   3. polish by evolution: sep-CMA-ES over all 12,384 weights, started ±0.05 around round 1,
#      30 generations of 32 robots (5 s each), the best robot's networks are the result.
# Everything is seeded and the solver is ODE's exact dWorldStep: the same build gives the same
# files (provenance.created_by names the build). 11.5 min on the shared 2-core machine, 20 min
# under heavy load (docs/evolution.md).
# Usage: docs/experiments/evolve_stand.sh [HEXAPOD] [OUT_DIR]
#   then: cp OUT_DIR/evolve/models/*.json tests/testdata/evolved_stand/
set -euo pipefail
hexapod=${1:-build/server/hexapod}
out=${2:-out/evolve_stand}
mkdir -p "$out"
train=(--joint all --inputs 6 --clusters 16 --epochs 1000 --seed 1 --workers 2)
joints="leg0.hip1 leg0.hip2 leg0.knee leg1.hip1 leg1.hip2 leg1.knee leg2.hip1 leg2.hip2 leg2.knee
leg3.hip1 leg3.hip2 leg3.knee leg4.hip1 leg4.hip2 leg4.knee leg5.hip1 leg5.hip2 leg5.knee"
# drive DIR REGEX: --drive flags putting the joints that match REGEX on DIR's networks.
drive() {
  for j in $joints; do
    if [[ $j =~ $2 ]]; then printf -- '--drive %s=lcnn:%s/%s.json ' "$j" "$1" "$j"; fi
  done
}

# 0. PID data: standing up from lying visits the varied states; the stand, the resting ones.
"$hexapod" record --seconds 10 --start lying --no-walk --out "$out/pid_lying.csv"
"$hexapod" record --seconds 5 --no-walk --out "$out/pid_stand.csv"
"$hexapod" train --data "$out/pid_lying.csv" "$out/pid_stand.csv" "${train[@]}" \
  --out "$out/round0" --json "$out/round0.json"

# 1. DAgger: the states the round-0 networks lead to, labelled by the PIDs.
# shellcheck disable=SC2046  # drive's flags are meant to split into words
"$hexapod" record --seconds 3 --no-walk $(drive "$out/round0" .) --out "$out/dagger_all_stand.csv"
# shellcheck disable=SC2046
"$hexapod" record --seconds 5 --no-walk --start lying $(drive "$out/round0" .) \
  --out "$out/dagger_all_lying.csv"
for kind in hip1 hip2 knee; do
  # shellcheck disable=SC2046
  "$hexapod" record --seconds 3 --no-walk $(drive "$out/round0" "\.$kind\$") \
    --out "$out/dagger_${kind}_stand.csv"
done
"$hexapod" train --data "$out/pid_lying.csv" "$out/pid_stand.csv" "$out/dagger_all_lying.csv" \
  "$out/dagger_all_stand.csv" "$out/dagger_hip1_stand.csv" "$out/dagger_hip2_stand.csv" \
  "$out/dagger_knee_stand.csv" "${train[@]}" --out "$out/round1" --json "$out/round1.json"

# 2. Evolution from round 1 (it runs every generation: --no-stop; the best robot is kept).
"$hexapod" evolve --task stand --controller lcnn --joints all --optimizer cmaes \
  --init "$out/round1" --init-spread 0.05 --no-stop --generations 30 --seed 1 --workers 2 \
  --out "$out/evolve" --picture "$out/evolve.png"
python3 - "$out/evolve/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print("best robot: mean joint fitness %.4f, worst joint %.4f, fell %s, target reached %s"
      % (d["best_fitness"], d["min_joint_fitness"], d["fell"], d["reached_target"]))
PY
