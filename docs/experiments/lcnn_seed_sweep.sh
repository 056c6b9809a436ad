#!/usr/bin/env bash
# Model selection by walking: runs the two-round recipe of lcnn_leg1_hip1.sh (imitate a 20 s PID
# walk, one 20 s DAgger round, 9 inputs, 16 clusters, 2000 epochs) for one joint and several
# seeds, walks 40 s with each round-1 model on that joint (hexapod compare) and prints one line
# per seed: raw and cycle-profile angle correlation, distance relative to the all-PID walk, fall,
# lateral drift. The seed of tests/testdata/leg1_hip1_lcnn.json was chosen with it (docs/lcnn.md).
# About 1–2 min per seed on one core.
# Usage: docs/experiments/lcnn_seed_sweep.sh [HEXAPOD] [OUT_DIR] [JOINT] [SEEDS...]
#   e.g. docs/experiments/lcnn_seed_sweep.sh build/server/hexapod out/sweep leg1.hip1 1 2 3 4 5 6 7 8
set -euo pipefail
hexapod=${1:-build/server/hexapod}
out=${2:-out/lcnn_seed_sweep}
joint=${3:-leg1.hip1}
shift $(($# < 3 ? $# : 3))
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3 4 5 6 7 8)
mkdir -p "$out"

"$hexapod" record --seconds 20 --out "$out/pid.csv" > /dev/null
for seed in "${seeds[@]}"; do
  dir="$out/$joint/seed$seed"
  mkdir -p "$dir"
  train=(--joint "$joint" --inputs 9 --clusters 16 --epochs 2000 --seed "$seed")
  "$hexapod" train --data "$out/pid.csv" "${train[@]}" --out "$dir/round0.json" > /dev/null 2>&1
  # A DAgger walk that diverges still gives its rows (kept as the partial file): use them.
  if ! "$hexapod" record --seconds 20 --drive "$joint=lcnn:$dir/round0.json" \
      --out "$dir/dagger1.csv" > /dev/null 2>&1; then
    mv "$dir/dagger1.csv.partial" "$dir/dagger1.csv"
  fi
  "$hexapod" train --data "$out/pid.csv" "$dir/dagger1.csv" "${train[@]}" \
    --out "$dir/round1.json" > /dev/null 2>&1
  "$hexapod" compare --joint "$joint=lcnn:$dir/round1.json" --seconds 40 \
    --json "$dir/compare.json" > /dev/null
  python3 - "$dir/compare.json" "$joint" "$seed" << 'PY'
import json, sys
d = json.load(open(sys.argv[1])); a = d["joints"][sys.argv[2]]["angle"]; s = d["swapped"]
print(f"{sys.argv[2]} seed {sys.argv[3]}: raw angle correlation {a['correlation']:+.3f}, "
      f"cycle profile {a['cycle_profile']['correlation']:.3f}, distance "
      f"{100 * d['distance_ratio']:.1f} %, fell {'yes' if s['fell'] else 'no'}, "
      f"lateral drift {s['lateral_drift_m_per_m']:.3f} m/m")
PY
done
