#!/usr/bin/env python3
"""Distance map and skeletonization against Python references, on the same void grid, in one run.

Usage: tools/bench/compare_edt.py SCENE [--res 128] [--runs 3] [--skelgi build/default/bin/skelgi]

Creates (once) a virtual environment in tools/bench/.venv with numpy, edt and scikit-image from PyPI, runs
`skelgi skeleton SCENE --res N --out TMP` to get grid.vti, then times, on the same solid grid:
  - our exact squared Euclidean distance map (`skelgi bench`, distance_map_ms, median of runs),
  - edt.edt (the `edt` package, exact Euclidean, one thread) on the void,
  - skimage.morphology.skeletonize (3-D, Lee 94) on the void, with its endpoint and loop counts,
and prints one JSON object with times, ratios and counts. Voxels beyond the grid count as void for us;
the references see the grid padded by one void layer so the border is treated the same way.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
VENV = os.path.join(HERE, ".venv")


def ensure_venv():
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py):
        subprocess.check_call([sys.executable, "-m", "venv", VENV])
        subprocess.check_call([py, "-m", "pip", "install", "--quiet", "numpy", "edt", "scikit-image"])
    return py


def voxel_set_b1(s):
    """Tunnels (b1) of a voxel set as a union of closed unit cubes, the way the skeleton tests count them
    (docs/skeleton.md): b0 with 26-adjacency, b2 from the 6-connected components of the complement that do
    not touch the border, chi = points - edges + squares - cubes of the closed cubes, b1 = b0 + b2 - chi.
    (E - V + C of the 26-neighbour voxel graph is no loop count: every 2x2 block of voxels is a clique of
    triangles, which counted 10^5 "loops" on two-rooms.)"""
    import itertools
    import numpy as np
    from scipy import ndimage
    dims = s.shape
    p = np.pad(s, 1)
    chi = 0
    for span in itertools.product((False, True), repeat=3):  # True: the face extends along that axis
        acc = None
        for offs in itertools.product(*[(1,) if sp else (0, 1) for sp in span]):
            sl = tuple(slice(o, o + (d if sp else d + 1)) for o, d, sp in zip(offs, dims, span))
            acc = p[sl] if acc is None else (acc | p[sl])
        chi += (-1) ** sum(span) * int(acc.sum())
    b0 = ndimage.label(s, structure=np.ones((3, 3, 3)))[1]
    b2 = ndimage.label(~p)[1] - 1  # the padded border's component is the unbounded one
    return int(b0 + b2 - chi)


def worker(args):
    import numpy as np
    import edt
    from skimage.morphology import skeletonize
    from scipy import ndimage
    sys.path.insert(0, HERE)
    from plot_skeleton import read_vti_solid
    dims, _, _, solid = read_vti_solid(os.path.join(args.dir, "grid.vti"))
    s = np.frombuffer(solid, dtype=np.uint8).reshape(dims[2], dims[1], dims[0])
    void = np.ascontiguousarray(s == 0)
    # edt measures distance to the nearest 0 (solid) and treats the array border as solid unless
    # black_border=False: that matches "the grid border is not a wall".
    times = []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        d = edt.edt(void, black_border=False, parallel=1)
        times.append((time.perf_counter() - t0) * 1e3)
    edt_ms = sorted(times)[len(times) // 2]
    t0 = time.perf_counter()
    sk = skeletonize(void) > 0
    skel_ms = (time.perf_counter() - t0) * 1e3
    # endpoints: skeleton voxels with exactly one 26-neighbour
    k = np.ones((3, 3, 3), dtype=np.int32)
    nb = ndimage.convolve(sk.astype(np.int32), k, mode="constant") - sk
    endpoints = int(np.sum(sk & (nb == 1)))
    v = int(sk.sum())
    loops = voxel_set_b1(sk)
    print(json.dumps({"voxels": int(void.size), "edt_ms": edt_ms, "edt_mvoxel_per_s": void.size / (edt_ms * 1e3),
                      "skimage_skeletonize_ms": skel_ms, "skimage_endpoints": endpoints,
                      "skimage_loops": loops, "skimage_voxels": v, "max_distance": float(d.max())}))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", nargs="?")
    ap.add_argument("--res", type=int, default=128)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--skelgi", default=os.path.join(HERE, "..", "..", "build", "default", "bin", "skelgi"))
    ap.add_argument("--worker", action="store_true")
    ap.add_argument("--dir")
    args = ap.parse_args()
    if args.worker:
        return worker(args)
    if not args.scene:
        ap.error("SCENE is required")
    py = ensure_venv()
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([args.skelgi, "skeleton", args.scene, "--res", str(args.res), "--out", tmp, "--json"],
                             check=True, capture_output=True, text=True).stdout
        ours = json.loads(out)
        bench = json.loads(subprocess.run([args.skelgi, "bench", args.scene, "--res", str(args.res), "--runs",
                                           str(args.runs), "--json"], check=True, capture_output=True, text=True).stdout)
        ref = json.loads(subprocess.run([py, __file__, "--worker", "--dir", tmp, "--runs", str(args.runs)],
                                        check=True, capture_output=True, text=True).stdout)
    sk = bench["skeleton"]
    report = {
        "scene": args.scene, "resolution": ours["resolution"], "runs": args.runs,
        "ours_distance_map_ms": sk["distance_map_ms"], "ours_distance_mvoxel_per_s": sk["distance_map_mvoxel_per_s"],
        "edt_ms": ref["edt_ms"], "edt_mvoxel_per_s": ref["edt_mvoxel_per_s"],
        "distance_speed_ratio_ours_over_edt": ref["edt_ms"] / sk["distance_map_ms"],
        "ours_skeleton_total_ms": sk["timings_ms"]["total"], "skimage_skeletonize_ms": ref["skimage_skeletonize_ms"],
        "skeleton_time_ratio_skimage_over_ours": ref["skimage_skeletonize_ms"] / sk["timings_ms"]["total"],
        "ours_endpoints": sk["endpoints"], "ours_graph_cycles": sk["graph_cycles"],
        "skimage_endpoints": ref["skimage_endpoints"], "skimage_loops": ref["skimage_loops"],
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    sys.exit(main())
