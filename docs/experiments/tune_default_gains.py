#!/usr/bin/env python3
"""Searches PID gains for the `default` preset: a (1+6) evolution strategy in log space.

Every candidate gives one gain set per joint kind (hip1, hip2, knee), each
`kp, ki, kd, torque_limit, integral_limit`, applied to all six legs through `hexapod simulate
--joint`. A candidate is scored on one 40 s walk (or, with --robust, by its *worst* walk among the gains
scaled by 0.95, 1.0 and 1.05), on the issue's acceptance figures: speed (whole run and
steady part, capped at 12 m/min), minus penalties for a fall, cycle CV above 8 %, drift above
0.08 m/m, heading change above 8°, and a gait that never settles or settles after 12 s.

Usage: tune_default_gains.py HEXAPOD START_JSON [--generations 80] [--seed 3] [--sigma 0.3]
                             [--robust] [--out log.jsonl]
Reproducible: same seed, same start, same build → the same search (dWorldStep is deterministic).
"""
import argparse
import json
import math
import os
import random
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor

KINDS = ["hip1", "hip2", "knee"]
LOW = [[5, 1, 0.01, 2, 0.01], [20, 5, 0.01, 5, 0.01], [10, 2, 0.005, 3, 0.01]]
HIGH = [[400, 400, 1.0, 60, 1.0], [600, 800, 1.0, 80, 1.0], [300, 600, 0.6, 60, 1.0]]


def simulate(hexapod, gains, seconds, workdir, tag):
    out = os.path.join(workdir, f"{tag}.json")
    args = [hexapod, "simulate", "--seconds", str(seconds), "--metrics", out]
    for leg in range(6):
        for kind, g in zip(KINDS, gains):
            args += ["--joint", f"leg{leg}.{kind}=pid:" + ",".join("%.4g" % x for x in g)]
    if subprocess.run(args, capture_output=True).returncode != 0:
        return None  # diverged
    with open(out) as f:
        return json.load(f)


def score(m):
    if m is None:
        return -100.0
    whole = 60 * m["distance_m"] / max(m["duration_s"] - 0.5, 1)
    s = min(m["speed_m_per_min"], whole, 12)
    s -= 15 * m["fell"]
    s -= 20 * max(0, m["cycle_period_cv"] - 0.08)
    s -= 30 * max(0, m["lateral_drift_m_per_m"] - 0.08)
    s -= 0.5 * max(0, abs(m["heading_change_deg"]) - 8)
    tts = m["time_to_stable_s"]
    s -= 3 if tts is None else 0.3 * max(0, tts - 12)
    return s


def scaled(gains, f):  # scale kp, ki, kd; keep the limits
    return [[x * (f if i < 3 else 1) for i, x in enumerate(row)] for row in gains]


def mutate(rng, gains, sigma):
    return [[min(max(x * math.exp(rng.gauss(0, sigma)), LOW[j][i]), HIGH[j][i])
             for i, x in enumerate(row)] for j, row in enumerate(gains)]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("hexapod")
    p.add_argument("start", help="JSON: [[hip1 5 values], [hip2 ...], [knee ...]]")
    p.add_argument("--generations", type=int, default=80)
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--robust", action="store_true", help="score the worst of gains x0.95/1/1.05")
    p.add_argument("--seconds", type=float, default=40)
    p.add_argument("--sigma", type=float, default=0.3, help="initial step (log scale)")
    p.add_argument("--out", default="tune_log.jsonl")
    a = p.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="tune_")

    factors = (0.95, 1.0, 1.05) if a.robust else (1.0,)

    def evaluate(kids, tag, pool):
        """Metrics of each kid (its worst over the factors), run two at a time."""
        jobs = [(i, f) for i in range(len(kids)) for f in factors]
        runs = list(pool.map(lambda j: simulate(a.hexapod, scaled(kids[j[0]], j[1]), a.seconds,
                                                work, f"{tag}_{j[0]}_{j[1]}"), jobs))
        n = len(factors)
        return [min(runs[i * n:(i + 1) * n], key=score) for i in range(len(kids))]

    best = json.loads(a.start)
    sigma = a.sigma
    with ThreadPoolExecutor(2) as pool, open(a.out, "a") as log:
        best_m = evaluate([best], "start", pool)[0]
        best_s = score(best_m)
        for gen in range(a.generations):
            kids = [mutate(rng, best, sigma) for _ in range(6)]
            improved = False
            for i, (kid, m) in enumerate(zip(kids, evaluate(kids, f"g{gen}", pool))):
                s = score(m)
                log.write(json.dumps({"gen": gen, "kid": i, "gains": kid, "score": s}) + "\n")
                if s > best_s:
                    best, best_s, best_m, improved = kid, s, m, True
            sigma = min(max(sigma * (1.2 if improved else 0.92), 0.05), 0.6)
            log.write(json.dumps({"gen": gen, "best": best, "score": best_s, "sigma": sigma,
                                  "metrics": best_m}) + "\n")
            log.flush()
            print(f"gen {gen:3d} score {best_s:7.3f} sigma {sigma:.3f}", flush=True)
    print(json.dumps(best))


if __name__ == "__main__":
    main()
