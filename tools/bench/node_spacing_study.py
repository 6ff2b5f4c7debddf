#!/usr/bin/env python3
"""Accuracy and cost of the skeleton versus SkeletonOptions::node_spacing (docs/accuracy.md
"Node spacing").

For each scene, resolution and spacing, runs
    skelgi compare SCENE --reference docs/accuracy/compare-<name>.json --res R --node-spacing S --no-probes --json
(the stored references: no path tracing), under /usr/bin/time for the peak RSS, and writes
    OUT/study.csv   one row per (scene, res, spacing, method): median, p90, within 2x, upper-bound fraction,
                    nodes, lattice nodes, nodes the points read, graph+map bytes, voxelize/skeleton/method ms,
                    wall time and peak RSS of the whole command
    OUT/study.md    per scene and resolution, one table: methods down, spacings across
Runs are sequential (one core for the heuristics, as in compare). Usage:
    tools/bench/node_spacing_study.py --skelgi build/h6/bin/skelgi --res 128 --out docs/accuracy/node-spacing
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import time

SCENES = {  # name -> (scene argument, stored reference)
    "cornell": ("builtin:cornell", "docs/accuracy/compare-cornell.json"),
    "two-rooms": ("builtin:two-rooms", "docs/accuracy/compare-two-rooms.json"),
    "corridor": ("tests/scenes/corridor.json", "docs/accuracy/compare-corridor.json"),
    "veach-door": ("tests/scenes/veach-door.json", "docs/accuracy/compare-veach-door.json"),
}
METHODS = ["backward", "forward", "reflective", "backward+direct", "forward+direct", "reflective+direct"]
FIELDS = ["scene", "res", "spacing", "method", "median", "p90", "within_2x", "upper", "method_ms", "graph_nodes",
          "lattice_nodes", "distinct_nodes_read", "points_without_node", "skeleton_bytes", "voxelize_ms",
          "skeleton_ms", "wall_s", "peak_rss_mib"]


def num(v):
    if v is None:
        return math.nan
    if v == "inf":
        return math.inf
    return float(v)


def run_one(skelgi, name, res, spacing):
    scene, ref = SCENES[name]
    cmd = ["/usr/bin/time", "-f", "RSS_KB %M", skelgi, "compare", scene, "--reference", ref, "--res", str(res),
           "--node-spacing", str(spacing), "--no-probes", "--json"]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f"node_spacing_study: {' '.join(cmd[3:])} failed (exit {p.returncode}):\n{p.stderr[-2000:]}")
    rss = re.findall(r"RSS_KB (\d+)", p.stderr)
    doc = json.loads(p.stdout)
    sk = doc["skeleton"]
    rows = []
    for m in METHODS:
        s = doc["summary"][m]
        rows.append({"scene": name, "res": res, "spacing": spacing, "method": m, "median": num(s["median_factor"]),
                     "p90": num(s["p90_factor"]), "within_2x": num(s["within_2x"]),
                     "upper": num(s["upper_bound_fraction"]), "method_ms": s["ms"], "graph_nodes": doc["graph_nodes"],
                     "lattice_nodes": sk["lattice_nodes"], "distinct_nodes_read": sk["distinct_nodes_read"],
                     "points_without_node": sk["points_without_node"], "skeleton_bytes": sk["bytes"],
                     "voxelize_ms": doc["voxelize_ms"], "skeleton_ms": doc["skeleton_ms"], "wall_s": wall,
                     "peak_rss_mib": int(rss[-1]) / 1024.0 if rss else math.nan})
    print(f"{name} res {res} spacing {spacing}: {doc['graph_nodes']} nodes, {sk['distinct_nodes_read']} read, "
          f"skeleton {doc['skeleton_ms']:.0f} ms, wall {wall:.1f} s", file=sys.stderr, flush=True)
    return rows


def g(v):
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    if isinstance(v, float) and math.isnan(v):
        return "-"
    return f"{v:.3g}"


def markdown(rows, spacings):
    out = []
    keys = sorted({(r["scene"], r["res"]) for r in rows}, key=lambda k: (list(SCENES).index(k[0]), k[1]))
    for scene, res in keys:
        sub = {(r["spacing"], r["method"]): r for r in rows if r["scene"] == scene and r["res"] == res}
        sp = [s for s in spacings if (s, METHODS[0]) in sub]
        out.append(f"**{scene}, res {res}**: median / p90 / within 2x / backward-style upper-bound fraction per "
                   "method; then the skeleton and its cost.\n")
        out.append("| method | " + " | ".join(f"spacing {s:g}" for s in sp) + " |")
        out.append("|---|" + "---|" * len(sp))
        for m in METHODS:
            cells = []
            best = min(sub[(s, m)]["median"] for s in sp)
            for s in sp:
                r = sub[(s, m)]
                c = f"{g(r['median'])} / {g(r['p90'])} / {100 * r['within_2x']:.0f} % / {100 * r['upper']:.0f} %"
                cells.append(f"**{c}**" if r["median"] == best else c)
            out.append(f"| {m} | " + " | ".join(cells) + " |")
        first = lambda s: sub[(s, METHODS[0])]
        out.append("| nodes (lattice points) | " + " | ".join(
            f"{first(s)['graph_nodes']} ({first(s)['lattice_nodes']})" for s in sp) + " |")
        out.append("| nodes the 200 points read | " + " | ".join(
            f"{first(s)['distinct_nodes_read']}" + (f" ({first(s)['points_without_node']} none)"
                                                    if first(s)['points_without_node'] else "") for s in sp) + " |")
        out.append("| graph + map MiB | " + " | ".join(f"{first(s)['skeleton_bytes'] / 1048576:.2f}" for s in sp) + " |")
        out.append("| voxelize + skeleton ms | " + " | ".join(
            f"{first(s)['voxelize_ms'] + first(s)['skeleton_ms']:.0f}" for s in sp) + " |")
        for m in ("backward+direct", "forward+direct", "reflective+direct"):
            out.append(f"| {m} own ms | " + " | ".join(f"{sub[(s, m)]['method_ms']:.1f}" for s in sp) + " |")
        out.append("| peak RSS MiB (whole compare) | " + " | ".join(f"{first(s)['peak_rss_mib']:.0f}" for s in sp) + " |")
        out.append("")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skelgi", default="build/default/bin/skelgi")
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--res", default="128")
    ap.add_argument("--spacings", default="0,0.25,0.5,1,2")
    ap.add_argument("--out", default="skelgi-out/node-spacing")
    ap.add_argument("--append", action="store_true", help="add to an existing study.csv instead of replacing it")
    ap.add_argument("--table-only", action="store_true", help="only rewrite study.md from an existing study.csv")
    a = ap.parse_args()
    scenes = a.scenes.split(",")
    for s in scenes:
        if s not in SCENES:
            sys.exit(f"node_spacing_study: unknown scene {s} (expected one of {', '.join(SCENES)})")
        if s in ("corridor", "veach-door") and not os.path.isdir("../shared/scenes"):
            sys.exit(f"node_spacing_study: {s} needs ../shared/scenes (run from the repository root)")
    spacings = [float(x) for x in a.spacings.split(",")]
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "study.csv")
    rows = []
    if (a.append or a.table_only) and os.path.exists(path):
        with open(path) as f:
            for r in csv.DictReader(f):
                r = {k: (v if k in ("scene", "method") else float(v)) for k, v in r.items()}
                for k in ("res", "graph_nodes", "lattice_nodes", "distinct_nodes_read", "points_without_node",
                          "skeleton_bytes"):
                    r[k] = int(r[k])
                rows.append(r)
    for s in ([] if a.table_only else scenes):
        for res in (int(x) for x in a.res.split(",")):
            rows = [r for r in rows if not (r["scene"] == s and r["res"] == res and r["spacing"] in spacings)]
            for sp in spacings:
                rows += run_one(a.skelgi, s, res, sp)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows)
    all_spacings = sorted({r["spacing"] for r in rows})
    with open(os.path.join(a.out, "study.md"), "w") as f:
        f.write(markdown(rows, all_spacings) + "\n")
    print(f"wrote {path}, {os.path.join(a.out, 'study.md')}", file=sys.stderr)


if __name__ == "__main__":
    main()
