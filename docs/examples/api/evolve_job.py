#!/usr/bin/env python3
"""Runs an evolve job on a Hexapod Lab server end to end, with nothing but Python's standard
library: submit the spec, follow its progress, fetch the result and the picture.

    python3 docs/examples/api/evolve_job.py [--url http://127.0.0.1:8080] [--token TOKEN]
"""

import argparse
import json
import sys
import time
import urllib.error
import urllib.request


def call(base, token, method, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(base + path, data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    if token:
        req.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            raw = r.read()
            return json.loads(raw) if r.headers.get_content_type() == "application/json" else raw
    except urllib.error.HTTPError as e:
        error = json.loads(e.read()).get("error", {})
        sys.exit(f"{method} {path}: {e.code} {error.get('code')}: {error.get('message')}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--token", default=None)
    ap.add_argument("--out", default="evolve.png", help="where to save the job's picture")
    args = ap.parse_args()

    # CMA-ES and DE on Rastrigin (n = 2, A = 2) over 5 seeds: seconds, not minutes.
    spec = {"kind": "evolve", "problem": "rastrigin", "dims": 2, "a": 2,
            "optimizer": "cmaes", "generations": 200, "seeds": {"first": 1, "last": 5}}
    job = call(args.url, args.token, "POST", "/api/jobs", spec)
    print(f"job {job['id']} {job['state']}")
    while job["state"] in ("queued", "running"):
        time.sleep(0.25)
        job = call(args.url, args.token, "GET", f"/api/jobs/{job['id']}")
        print(f"  {job['state']:9} {100 * job['progress']:5.1f} %  {job['message']}")
    if job["state"] != "succeeded":
        sys.exit(f"job {job['state']}: {job['error']}")

    result = call(args.url, args.token, "GET", f"/api/jobs/{job['id']}/result")
    summary = result["summary"]
    print(f"median best value {summary['median']:.3g}, "
          f"{100 * summary['fraction_below']:.0f} % of seeds below {summary['threshold']:g}")
    for a in job["artifacts"]:
        if a["role"] == "picture":
            with open(args.out, "wb") as f:
                f.write(call(args.url, args.token, "GET", f"/api/jobs/{job['id']}/artifacts/{a['name']}"))
            print(f"picture -> {args.out}")


if __name__ == "__main__":
    main()
