#!/usr/bin/env python3
"""Skeleton build phases per voxel and per void voxel, several scenes and resolutions side by side.

ROUNDS rounds, each running `skelgi skeleton SCENE --res RES --cpu-voxelizer --threads 1 --json` once per
(scene, res) pair (interleaved, so all pairs see the same load); medians per phase of `timings_ms`, divided
by the grid's voxels and by its void voxels (`void_voxels`), in nanoseconds.

    python3 tools/bench/phase_per_voxel.py --skelgi build/default/bin/skelgi --rounds 3 \
        --res 128,256 builtin:cornell builtin:two-rooms
A scene given as SCENE@RES runs at that resolution only (with --res '' for none of the others).
"""
import argparse
import json
import statistics
import subprocess
import sys

PHASES = ["distance", "opening", "collapse", "graph", "mapping", "total"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skelgi", default="build/default/bin/skelgi")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--res", default="128,256", help="comma-separated resolutions")
    ap.add_argument("scenes", nargs="+")
    a = ap.parse_args()
    if a.rounds < 1:
        sys.exit("phase_per_voxel.py: --rounds must be at least 1")
    try:
        resolutions = [int(r) for r in a.res.split(",") if r]
    except ValueError:
        sys.exit(f"phase_per_voxel.py: --res {a.res}: expected comma-separated whole numbers")
    pairs = [(s, r) for r in resolutions for s in a.scenes if "@" not in s]
    for s in a.scenes:  # SCENE@RES: that scene at that resolution only
        if "@" in s:
            scene, _, res = s.rpartition("@")
            if not res.isdigit():
                sys.exit(f"phase_per_voxel.py: {s}: expected SCENE@RES with a whole number")
            pairs.append((scene, int(res)))
    times = {p: {k: [] for k in PHASES} for p in pairs}
    info = {}
    for _ in range(a.rounds):
        for scene, res in pairs:
            cmd = [a.skelgi, "skeleton", scene, "--res", str(res), "--cpu-voxelizer", "--threads", "1", "--json"]
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            if p.returncode != 0:
                sys.exit(f"phase_per_voxel.py: {' '.join(cmd)} failed: {p.stderr.strip()}")
            j = json.loads(p.stdout)
            d = j["resolution"]
            info[(scene, res)] = (d, d[0] * d[1] * d[2], j["void_voxels"])
            for k in PHASES:
                times[(scene, res)][k].append(j["timings_ms"][k])
    print("| scene, res (grid) | voxels | void | " + " | ".join(f"{k} ms" for k in PHASES) +
          " | total ns / voxel | total ns / void voxel | " + " | ".join(f"{k} ns / void" for k in PHASES[:-1]) + " |")
    print("|---" * (3 + 2 * len(PHASES) + 1) + "|")
    for scene, res in pairs:
        d, n, void = info[(scene, res)]
        med = {k: statistics.median(v) for k, v in times[(scene, res)].items()}
        per_void = " | ".join(f"{med[k] * 1e6 / void:.0f}" for k in PHASES[:-1])
        print(f"| {scene} {res} ({d[0]}x{d[1]}x{d[2]}) | {n} | {void} | " + " | ".join(f"{med[k]:.0f}" for k in PHASES) +
              f" | {med['total'] * 1e6 / n:.0f} | {med['total'] * 1e6 / void:.0f} | {per_void} |", flush=True)


if __name__ == "__main__":
    main()
