#!/usr/bin/env python3
"""`skelgi bench --json` prints each block once: no key twice in one object, the top level holds exactly
the run's facts and one key per section, and no object of two or more keys appears under two top-level keys
(a section copied to the top level would; within one section equal values can be a coincidence: with one
light, per_light_ms equals total_ms), and the light section carries the region transport's per-light time,
build time and resident bytes; `--transport-light-rays` and `--transport-coarse` reach the transport (its
light ray count, no coarse level). Usage: bench_json_test.py SKELGI. Standard library only.
"""
import json
import subprocess
import sys

TOP_LEVEL = {"scene", "runs", "triangles", "voxelize_cpu_ms", "resolution", "skeleton", "door_edit", "lights", "voxelize", "frame_ms"}


def no_duplicate_keys(pairs):
    keys = [k for k, _ in pairs]
    repeated = {k for k in keys if keys.count(k) > 1}
    if repeated:
        sys.exit(f"keys repeated in one object: {sorted(repeated)}")
    return dict(pairs)


def blocks(value, path, out):
    if isinstance(value, dict):
        if len(value) >= 2:
            out.setdefault(json.dumps(value, sort_keys=True), []).append(path)
        for k, v in value.items():
            blocks(v, f"{path}.{k}", out)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            blocks(v, f"{path}[{i}]", out)


def main():
    cmd = [sys.argv[1], "bench", "builtin:cornell", "--res", "16", "--runs", "1", "--frames", "2", "--width", "32", "--height",
           "24", "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit code {p.returncode}\n{p.stderr}")
    doc = json.loads(p.stdout, object_pairs_hook=no_duplicate_keys)
    if set(doc) != TOP_LEVEL:
        sys.exit(f"top-level keys {sorted(doc)}, expected {sorted(TOP_LEVEL)}")
    # The region transport's figures sit in the light section.
    lights = doc["lights"]
    for key in ("transport", "transport_total"):
        if not lights["per_light_ms"].get(key, 0) > 0:
            sys.exit(f"lights.per_light_ms.{key} missing or not positive: {lights['per_light_ms']}")
    if not (lights.get("transport_build_ms", 0) > 0 and lights.get("transport_bytes", 0) > 0):
        sys.exit(f"lights.transport_build_ms / transport_bytes missing: {lights.get('transport_error')}")
    rays_ms = lights.get("transport_light_rays_ms", {})
    if not (rays_ms.get("batched", 0) > 0 and rays_ms.get("one_at_a_time", 0) > 0):
        sys.exit(f"lights.transport_light_rays_ms.batched / one_at_a_time missing: {rays_ms}")
    phases = lights.get("transport_build_phases_ms", {})
    expected = {"embree_scene", "regions", "receivers", "patches", "form_factors", "rows", "coarse", "emitters"}
    if set(phases) != expected or min(phases.values()) < 0:
        sys.exit(f"lights.transport_build_phases_ms: {phases}, expected the keys {sorted(expected)}")
    if sum(phases.values()) > 1.01 * lights["transport_build_ms"] + 0.1:
        sys.exit(f"the build's phases {phases} add up to more than transport_build_ms {lights['transport_build_ms']}")
    seen = {}
    blocks(doc, "$", seen)
    top = lambda path: path.split(".")[1].split("[")[0] if "." in path else "$"
    repeated = [paths for paths in seen.values() if len({top(p) for p in paths}) > 1]
    if repeated:
        sys.exit(f"blocks printed more than once: {repeated}")
    if not lights["transport"].get("coarse_patches", 0) > 0:
        sys.exit(f"lights.transport.coarse_patches missing or 0 by default: {lights['transport']}")
    # The transport's knobs reach it.
    cmd = [sys.argv[1], "bench", "builtin:cornell", "--res", "16", "--runs", "1", "--json", "--transport-light-rays", "512",
           "--transport-coarse", "0"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit code {p.returncode}\n{p.stderr}")
    t = json.loads(p.stdout)["lights"]["transport"]
    if t.get("light_rays") != 512 or t.get("coarse_patches") != 0 or t.get("coarse_corrections") != 0:
        sys.exit(f"--transport-light-rays 512 --transport-coarse 0 not applied: {t}")
    if doc["door_edit"].get("skipped") is None:
        sys.exit(f"door_edit on cornell: {doc['door_edit']}")
    # The door's edit: replayed and timed both ways, with the whole build's topology.
    cmd = [sys.argv[1], "bench", "builtin:two-rooms", "--res", "32", "--runs", "1", "--json"]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit code {p.returncode}\n{p.stderr}")
    d = json.loads(p.stdout)["door_edit"]
    if not (d["door_edit_incremental"] and d["door_edit_same_topology"] and d["door_edit_ms"]["incremental"] > 0
            and d["door_edit_ms"]["full"] > 0 and [e["to"] for e in d["edits"]] == ["closed", "open"]):
        sys.exit(f"door_edit on two-rooms: {d}")
    print(f"ok: {len(doc)} top-level keys, {len(seen)} distinct blocks")


if __name__ == "__main__":
    main()
