#!/usr/bin/env python3
"""The skeleton build against its peers on one core, side by side, and the table in docs/benchmarks.md.

Usage: tools/bench/compare_peers.py [--skelgi BIN] [--rounds 3] [--case SCENE:RES ...] [--write-docs FILE]

Peers (Python, from the venv tools/bench/.venv that `tools/setup.sh --bench` installs; without it the
script says so and exits 0): `edt.edt(void, black_border=False, parallel=1)` against our distance phase,
and `skimage.morphology.skeletonize` (3-D) against our whole build and each of its phases. Per case the
void grid comes from one `skelgi skeleton SCENE --res N --cpu-voxelizer --out TMP` (grid.vti); then each
round runs, one after the other, `skelgi skeleton ... --threads 1 --json` (its timings_ms) and one worker
process timing edt and skeletonize on that same grid, so load changes hit both alike; the table gives the
medians over the rounds. Prints one JSON object; with --write-docs it replaces the text between
`<!-- peers:begin -->` and `<!-- peers:end -->` in FILE with the table.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
VENV_PY = os.path.join(HERE, ".venv", "bin", "python")
DEFAULT_CASES = ["builtin:two-rooms:128", "tests/scenes/corridor.json:128", "builtin:cornell:128",
                 "builtin:two-rooms:256", "builtin:cornell:256"]
PHASES = ["distance", "opening", "collapse", "graph", "mapping"]


def worker(grid_dir):
    """One round of the peers on grid.vti: edt and skeletonize, once each, times in ms."""
    import numpy as np
    import edt
    from skimage.morphology import skeletonize
    sys.path.insert(0, HERE)
    from plot_skeleton import read_vti_solid
    dims, _, _, solid = read_vti_solid(os.path.join(grid_dir, "grid.vti"))
    void = np.ascontiguousarray(np.frombuffer(solid, dtype=np.uint8).reshape(dims[2], dims[1], dims[0]) == 0)
    t0 = time.perf_counter()
    edt.edt(void, black_border=False, parallel=1)  # the grid border is not a wall, as ours
    edt_ms = (time.perf_counter() - t0) * 1e3
    t0 = time.perf_counter()
    skeletonize(void)
    skel_ms = (time.perf_counter() - t0) * 1e3
    print(json.dumps({"edt_ms": edt_ms, "skimage_ms": skel_ms}))


def run_json(cmd):
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def measure(skelgi, scene, res, rounds):
    with tempfile.TemporaryDirectory() as tmp:
        base = [skelgi, "skeleton", scene, "--res", str(res), "--cpu-voxelizer", "--threads", "1", "--json"]
        first = run_json(base + ["--out", tmp])
        ours, edt_ms, skimage_ms = [], [], []
        for _ in range(rounds):
            ours.append(run_json(base)["timings_ms"])
            peer = run_json([VENV_PY, __file__, "--worker", tmp])
            edt_ms.append(peer["edt_ms"])
            skimage_ms.append(peer["skimage_ms"])
    med = {k: statistics.median(t[k] for t in ours) for k in PHASES + ["total"]}
    return {"scene": scene, "res": res, "grid": first["resolution"], "rounds": rounds, "ours_ms": med,
            "edt_ms": statistics.median(edt_ms), "skimage_ms": statistics.median(skimage_ms),
            "distance_speedup_over_edt": statistics.median(edt_ms) / med["distance"],
            "total_speedup_over_skimage": statistics.median(skimage_ms) / med["total"]}


def table(rows):
    out = ["| scene, res (grid) | ours distance / edt ms (speed-up) | ours total / skimage ms (speed-up) | "
           "ours phases ms: distance, opening, collapse, graph, mapping |", "|---|---|---|---|"]
    for r in rows:
        o = r["ours_ms"]
        grid = "x".join(str(v) for v in r["grid"])
        out.append(f"| {r['scene']} {r['res']} ({grid}) | {o['distance']:.1f} / {r['edt_ms']:.1f} "
                   f"({r['distance_speedup_over_edt']:.2f}x) | {o['total']:.0f} / {r['skimage_ms']:.0f} "
                   f"({r['total_speedup_over_skimage']:.2f}x) | " + ", ".join(f"{o[k]:.0f}" for k in PHASES) + " |")
    return "\n".join(out)


def write_docs(path, text):
    with open(path) as f:
        doc = f.read()
    begin, end = "<!-- peers:begin -->", "<!-- peers:end -->"
    i, j = doc.find(begin), doc.find(end)
    if i < 0 or j < i:
        sys.exit(f"compare_peers: {path} has no '{begin}' ... '{end}' block to replace")
    with open(path, "w") as f:
        f.write(doc[:i + len(begin)] + "\n" + text + "\n" + doc[j:])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--skelgi", default=os.path.join(HERE, "..", "..", "build", "default", "bin", "skelgi"))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--case", action="append", help="SCENE:RES (repeatable; default: the five rows of the table)")
    ap.add_argument("--write-docs", metavar="FILE")
    ap.add_argument("--worker", metavar="GRID_DIR", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        return worker(args.worker)
    if args.rounds < 1:
        sys.exit("compare_peers: --rounds must be at least 1")
    if not os.path.exists(VENV_PY) or subprocess.run([VENV_PY, "-c", "import edt, skimage, numpy"],
                                                     capture_output=True).returncode != 0:
        print("compare_peers: skipped: no tools/bench/.venv with numpy, edt and scikit-image "
              "(install it with tools/setup.sh --bench)")
        return 0
    if not os.path.exists(args.skelgi):
        sys.exit(f"compare_peers: no skelgi binary at {args.skelgi} (build it or pass --skelgi)")
    rows = []
    for case in args.case or DEFAULT_CASES:
        scene, _, res = case.rpartition(":")
        if not scene or not res.isdigit():
            sys.exit(f"compare_peers: --case expects SCENE:RES, got '{case}'")
        rows.append(measure(args.skelgi, scene, int(res), args.rounds))
        print(table(rows[-1:]).splitlines()[-1], file=sys.stderr)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    report = {"rounds": args.rounds, "load_average_at_end": load, "rows": rows}
    print(json.dumps(report, indent=2))
    if args.write_docs:
        cmd = "python3 tools/bench/compare_peers.py --rounds " + str(args.rounds) + " --write-docs docs/benchmarks.md"
        write_docs(args.write_docs, f"`{cmd}`: medians of {args.rounds} interleaved rounds, one core, load average "
                   f"{load:.1f} at the end.\n\n" + table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
