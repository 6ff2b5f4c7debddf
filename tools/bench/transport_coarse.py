#!/usr/bin/env python3
"""The region transport's per-light step with and without its coarse level, side by side.

Per round and scene, `skelgi bench SCENE --res RES --runs RUNS --json --transport-coarse C` once for each C
(interleaved, so every setting sees the same load); medians over the rounds of
`lights.per_light_ms.transport`, with the sweeps and coarse corrections of the first round (they do not
depend on the load). Prints a Markdown table.

    python3 tools/bench/transport_coarse.py --skelgi build/default/bin/skelgi --rounds 3 [--coarse 32,0] SCENE...
"""
import argparse
import json
import statistics
import subprocess
import sys


def bench(skelgi, scene, res, runs, coarse):
    cmd = [skelgi, "bench", scene, "--res", str(res), "--runs", str(runs), "--json", "--transport-coarse", str(coarse)]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit(f"transport_coarse.py: {' '.join(cmd)} failed: {p.stderr.strip()}")
    lights = json.loads(p.stdout)["lights"]
    if "transport" not in lights:
        sys.exit(f"transport_coarse.py: {scene}: no transport in the bench ({lights.get('transport_error', '?')})")
    t = lights["transport"]
    return lights["per_light_ms"]["transport"], t["sweeps"], t.get("coarse_corrections", 0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--skelgi", default="build/default/bin/skelgi")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--res", type=int, default=128)
    ap.add_argument("--coarse", default="32,0", help="comma-separated --transport-coarse values (0: none)")
    a = ap.parse_args()
    settings = [int(c) for c in a.coarse.split(",")]
    ms, passes = {}, {}
    for _ in range(a.rounds):
        for scene in a.scenes:
            for c in settings:
                step, sweeps, corrections = bench(a.skelgi, scene, a.res, a.runs, c)
                ms.setdefault((scene, c), []).append(step)
                passes.setdefault((scene, c), (sweeps, corrections))
    print("| scene | " + " | ".join(f"coarse {c}: step ms (sweeps + corrections)" for c in settings) + " |")
    print("|---" * (len(settings) + 1) + "|")
    for scene in a.scenes:
        cells = []
        for c in settings:
            s, k = passes[(scene, c)]
            cells.append(f"{statistics.median(ms[(scene, c)]):.2f} ({s} + {k})")
        print(f"| {scene} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
