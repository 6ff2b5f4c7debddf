#!/usr/bin/env python3
"""Per-pixel accuracy must not regress: runs `skelgi compare SCENE --pixels` on a small image (the path-traced
reference is cached in the build tree, so only the first run traces) and fails when a method's median or p90
factor error is more than 10 % above the figure recorded in pixel_bounds.json (the same figures as
docs/accuracy.md, "Per pixel, small image"), when it has more seams (region borders where it jumps while the
reference is flat) than recorded, or when a unit the reference says is dark gets light.

    pixel_accuracy_test.py SKELGI BOUNDS_JSON CACHE_DIR OUT_DIR
"""
import json
import subprocess
import sys

from pixel_json import FACTOR_KEYS, factor

MARGIN = 1.10


def main():
    skelgi, bounds_file, cache, out = sys.argv[1:5]
    with open(bounds_file) as f:
        bounds = json.load(f)
    failures = 0
    for case in bounds["cases"]:
        cmd = [skelgi, "compare", case["scene"], "--pixels", "--camera", case["camera"], "--json", "--cache-dir", cache,
               "--images", f"{out}/{case['name']}"] + bounds["options"]
        run = subprocess.run(cmd, capture_output=True, text=True)
        if run.returncode != 0:
            print(f"{case['name']}: {' '.join(cmd)} exited {run.returncode}\n{run.stderr}")
            failures += 1
            continue
        pixels = json.loads(run.stdout)["pixels"]
        for method, expected in case["methods"].items():
            got = pixels[method]
            for key in FACTOR_KEYS:
                value = factor(got[key])
                limit = expected[key] * MARGIN
                status = "ok" if value <= limit else "REGRESSED"
                print(f"{case['name']} {method} {key}: {value:.3f} (recorded {expected[key]:.3f}, limit {limit:.3f}) {status}")
                failures += status != "ok"
            if got["seams"] > expected["seams"]:
                print(f"{case['name']} {method}: {got['seams']} seams of {got['region_borders']} region borders "
                      f"(recorded {expected['seams']}) REGRESSED")
                failures += 1
            if got["lit_in_dark"] != 0:
                print(f"{case['name']} {method}: {got['lit_in_dark']} units lit where the reference is dark")
                failures += 1
    print(f"pixel accuracy: {failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
