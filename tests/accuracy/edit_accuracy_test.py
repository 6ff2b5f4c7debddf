#!/usr/bin/env python3
"""A door edit's skeleton must light the pixels as well as a whole build: runs `skelgi compare SCENE --pixels`
on a small image twice per edit, once with the skeleton built from nothing and once as an edit of the other
door state's (`--edit-from`, docs/skeleton.md "Edits"), and fails when any method's median or p90 factor
error at any camera differs by more than 5 % between the two, when a sealed room gets light, or when the
edit was not replayed (the reference is cached in the build tree, so only the first run traces).

    edit_accuracy_test.py SKELGI CACHE_DIR
"""
import json
import subprocess
import sys

from pixel_json import FACTOR_KEYS, factor

# The settings of docs/accuracy.md's per-pixel tables (res 128, 160 x 120, 256 spp). On smaller images or
# skeletons the heuristics at the dark camera (lit only through the door, 8x off either way) move by up to
# 40 % when a curve end moves by one voxel (docs/skeleton.md, "Edits").
OPTIONS = ["--width", "160", "--height", "120", "--spp", "256", "--res", "128", "--no-probes", "--json"]
EDITS = [("builtin:two-rooms?door=closed", "builtin:two-rooms"), ("builtin:two-rooms", "builtin:two-rooms?door=closed")]
TOLERANCE = 1.05


def compare(skelgi, scene, cache, extra):
    cmd = [skelgi, "compare", scene, "--pixels", "--cache-dir", cache] + OPTIONS + extra
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"{' '.join(cmd)} exited {run.returncode}\n{run.stderr}")
    return json.loads(run.stdout)


def main():
    skelgi, cache = sys.argv[1:3]
    failures = 0
    for scene, edit_from in EDITS:
        whole = compare(skelgi, scene, cache, [])
        edited = compare(skelgi, scene, cache, ["--edit-from", edit_from])
        info = edited.get("skeleton_edit", {})
        if not info.get("incremental"):
            print(f"{scene} from {edit_from}: not replayed: {info}")
            failures += 1
        for cw, ce in zip(whole["cameras"], edited["cameras"]):
            for method, w in cw["pixels"].items():
                if method == "reference":
                    continue
                e = ce["pixels"][method]
                for key in FACTOR_KEYS:
                    a, b = factor(w[key]), factor(e[key])
                    same = a == b or (a > 0 and b > 0 and max(a / b, b / a) <= TOLERANCE)
                    print(f"{scene} from {edit_from}, camera {cw['camera']}, {method} {key}: whole {a:.3f}, edit {b:.3f}"
                          f" {'ok' if same else 'DIFFERS'}")
                    failures += not same
                if e["lit_in_dark"] != 0:
                    print(f"{scene} from {edit_from}, camera {cw['camera']}, {method}: {e['lit_in_dark']} units lit in the dark")
                    failures += 1
    print(f"edit accuracy: {failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
