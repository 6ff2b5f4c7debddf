#!/usr/bin/env python3
"""`skelgi sweep SCENE --light-move` on a tiny case: the JSON (on stdout and in light-move.json, the same)
holds every method with finite errors and positive times, one figure per step, the budgeted methods once per
budget with settings that grow with it, a winner per budget; the PNG and SVG plots exist and name the
methods; bad --budgets give exit code 1 and one error line before any work, and so does a scene whose only
light is a sun.
Usage: light_move_test.py SKELGI OUT_DIR. Standard library only.
"""
import json
import math
import os
import subprocess
import sys

FIXED = ["backward", "forward", "reflective", "transport"]
BUDGETED = {"probes": "rays_per_probe", "path_tracer": "spp"}
STEPS = 2
BUDGETS = [0.5, 8.0]


def fail(message):
    sys.exit(f"light_move_test: {message}")


def finite_figures(where, entry):
    for key in ("time_ms", "median", "p90"):
        v = entry.get(key)
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            fail(f"{where}.{key} = {v!r}: not a finite number")
    if not entry["time_ms"] > 0:
        fail(f"{where}.time_ms = {entry['time_ms']}: not positive")
    if not 1.0 <= entry["median"] <= entry["p90"]:
        fail(f"{where}: median {entry['median']} and p90 {entry['p90']} are not factors with median <= p90")
    if len(entry["steps"]) != STEPS:
        fail(f"{where}: {len(entry['steps'])} step figures, expected {STEPS}")
    for i, s in enumerate(entry["steps"]):
        for key in ("time_ms", "median", "p90"):
            if not isinstance(s.get(key), (int, float)) or not math.isfinite(s[key]):
                fail(f"{where}.steps[{i}].{key} = {s.get(key)!r}")


def check_doc(doc):
    for key in ("scene", "camera", "width", "height", "spp", "res", "update_threads", "budgets_ms", "path", "references",
                "calibration", "methods", "winners"):
        if key not in doc:
            fail(f"no key '{key}'")
    if doc["update_threads"] != 1:
        fail("updates not timed on one thread")
    if doc["budgets_ms"] != BUDGETS:
        fail(f"budgets_ms {doc['budgets_ms']}, expected {BUDGETS}")
    if len(doc["path"]["positions"]) != STEPS or len(doc["references"]) != STEPS:
        fail("one position and one reference per step expected")
    start = doc["path"]["start"]
    last = doc["path"]["positions"][-1]
    moved = math.dist(start, last)
    if not abs(moved - STEPS * doc["path"]["step_length"]) < 1e-4 * max(1.0, moved) or not moved > 0:
        fail(f"the light moved {moved}, expected {STEPS} steps of {doc['path']['step_length']}")
    methods = doc["methods"]
    for name in FIXED:
        if methods.get(name, {}).get("kind") != "fixed":
            fail(f"methods.{name}: missing or not a fixed-cost method")
        finite_figures(f"methods.{name}", methods[name])
    for s in methods["transport"]["steps"]:
        if not s.get("sweeps", 0) >= 1:
            fail("transport: no sweeps recorded for a step")
    for name, setting in BUDGETED.items():
        entry = methods.get(name, {})
        if entry.get("kind") != "budget" or [b["budget_ms"] for b in entry.get("budgets", [])] != BUDGETS:
            fail(f"methods.{name}: expected one entry per budget {BUDGETS}")
        settings = [b[setting] for b in entry["budgets"]]
        if settings != sorted(settings) or settings[0] < 1:
            fail(f"methods.{name}: {setting} {settings} do not grow with the budget")
        for b in entry["budgets"]:
            finite_figures(f"methods.{name}[{b['budget_ms']}]", b)
    if [w["budget_ms"] for w in doc["winners"]] != BUDGETS:
        fail("one winner entry per budget expected")


def main():
    skelgi, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    folder = os.path.join(out, "lm")
    base = [skelgi, "sweep", "builtin:two-rooms", "--light-move", "--width", "32", "--height", "24", "--spp", "16",
            "--res", "32", "--steps", str(STEPS), "--repeats", "1", "--cache-dir", os.path.join(out, "cache"),
            "--out", folder, "--force"]
    # Bad budgets: refused before any work, with one line naming the option.
    for bad in ["", "-1", "0", "nan", "1,,4", "4,abc", "inf"]:
        p = subprocess.run(base + ["--budgets", bad], capture_output=True, text=True, timeout=60)
        lines = p.stderr.strip().splitlines()
        if p.returncode != 1 or len(lines) != 1 or not lines[0].startswith("skelgi: error: --budgets"):
            fail(f"--budgets {bad!r}: exit code {p.returncode}, stderr {p.stderr!r}")
    # A scene lit only by a sun has nothing to move: one line saying so.
    sun = [a if a != "builtin:two-rooms" else "builtin:atrium" for a in base]
    p = subprocess.run(sun + ["--budgets", "1"], capture_output=True, text=True, timeout=120)
    lines = p.stderr.strip().splitlines()
    if p.returncode != 1 or not lines or "only lights are suns" not in lines[-1]:
        fail(f"a sun-lit scene: exit code {p.returncode}, stderr {p.stderr!r}")
    p = subprocess.run(base + ["--budgets", "8,0.5", "--json"], capture_output=True, text=True, timeout=300)
    print(p.stderr, end="")
    if p.returncode != 0:
        fail(f"exit code {p.returncode}")
    doc = json.loads(p.stdout)
    check_doc(doc)
    with open(os.path.join(folder, "light-move.json")) as f:
        if json.load(f) != doc:
            fail("light-move.json differs from what --json printed")
    with open(os.path.join(folder, "light-move.png"), "rb") as f:
        png = f.read()
    if not png.startswith(b"\x89PNG\r\n\x1a\n") or len(png) < 1000:
        fail("light-move.png is not a PNG plot")
    with open(os.path.join(folder, "light-move.svg")) as f:
        svg = f.read()
    for name in FIXED + ["probes", "path tracer"]:
        if f">{name}</text>" not in svg:
            fail(f"light-move.svg has no legend entry '{name}'")
    with open(os.path.join(folder, "light-move.md")) as f:
        if "| budget ms | best median (method) | best p90 (method) |" not in f.read():
            fail("light-move.md has no winners table")
    print("light_move_test: ok")


if __name__ == "__main__":
    main()
