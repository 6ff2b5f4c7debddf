#!/usr/bin/env python3
"""Wall time of `skelgi skeleton SCENE --res auto` against one build at the resolution it picks.

Per scene: one `--res auto --json` run to learn the picked resolution, then ROUNDS rounds, each running
`--res auto` and `--res PICKED` once (interleaved, so both see the same load); medians of the process wall
times. Extra arguments after `--` go to every skelgi run (e.g. `-- --cpu-voxelizer`).

    python3 tools/bench/res_auto.py --skelgi build/default/bin/skelgi --rounds 3 SCENE... [-- ARGS...]
"""
import argparse
import json
import statistics
import subprocess
import sys
import time


def run(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"res_auto.py: {' '.join(cmd)} failed: {p.stderr.strip()}")
    return dt, p.stdout


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skelgi", default="build/default/bin/skelgi")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("scenes", nargs="+")
    a = ap.parse_args(argv)
    if a.rounds < 1:
        sys.exit("res_auto.py: --rounds must be at least 1")
    print("| scene | picked res (grid) | --res auto s | --res picked s | auto / picked |")
    print("|---|---|---|---|---|")
    for scene in a.scenes:
        _, out = run([a.skelgi, "skeleton", scene, "--res", "auto", "--json", *extra])
        j = json.loads(out)
        res = max(j["resolution"]) if isinstance(j.get("resolution"), list) else None
        choice = j.get("resolution_choice", "")
        picked = int(choice.split(":")[0].split()[1]) if choice.startswith("res ") else res
        grid = "x".join(str(d) for d in j["resolution"]) if isinstance(j.get("resolution"), list) else "?"
        auto_t, one_t = [], []
        for _ in range(a.rounds):
            auto_t.append(run([a.skelgi, "skeleton", scene, "--res", "auto", "--json", *extra])[0])
            one_t.append(run([a.skelgi, "skeleton", scene, "--res", str(picked), "--json", *extra])[0])
        ma, mo = statistics.median(auto_t), statistics.median(one_t)
        print(f"| {scene} | {picked} ({grid}) | {ma:.3f} | {mo:.3f} | {ma / mo:.2f} |", flush=True)


if __name__ == "__main__":
    main()
