#!/usr/bin/env bash
# Trains the LCNN for Leg-1's Hip-1 that tests/testdata/leg1_hip1_lcnn.json holds, in two rounds:
#   1. imitate a 20 s PID walk (9 inputs: angles, foot force, joint rates);
#   2. walk 20 s with that network on the joint while the PID labels the states it visits
#      (record --drive, DAgger), and train again on both recordings.
# Then compares the result with the all-PID walk (40 s). Same build → the same model, bit for bit.
#
# The seed (split, initial weights; both rounds) is chosen by walking: docs/experiments/
# lcnn_seed_sweep.sh runs this recipe for seeds 1–8 and seed 4 is the one whose walk stays in step
# with the PID walk (raw angle correlation 0.95; docs/lcnn.md has the table and why it varies).
# Usage: docs/experiments/lcnn_leg1_hip1.sh [HEXAPOD] [OUT_DIR] [SEED]
set -euo pipefail
hexapod=${1:-build/server/hexapod}
out=${2:-out/lcnn_leg1_hip1}
seed=${3:-4}
mkdir -p "$out"
train=(--joint leg1.hip1 --inputs 9 --clusters 16 --epochs 2000 --seed "$seed")

"$hexapod" record --seconds 20 --out "$out/pid.csv"
"$hexapod" train --data "$out/pid.csv" "${train[@]}" --out "$out/round0.json"
"$hexapod" record --seconds 20 --drive "leg1.hip1=lcnn:$out/round0.json" --out "$out/dagger1.csv"
"$hexapod" train --data "$out/pid.csv" "$out/dagger1.csv" "${train[@]}" --out "$out/round1.json" \
  --picture "$out/round1.png"
"$hexapod" compare --joint "leg1.hip1=lcnn:$out/round1.json" --seconds 40 \
  --json "$out/compare.json" --picture "$out/compare.png"
