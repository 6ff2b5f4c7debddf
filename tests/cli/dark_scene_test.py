#!/usr/bin/env python3
"""A scene without lights or cameras (an OBJ quad) through every command that loads it.

render and view light it with the default point light from the default camera (one warning line each for
the light and the camera), and --no-default-light renders it black with exit code 0; compare says there
are no lights and what to do (exit 1, one line); bench skips its light sections; info warns.
Usage: dark_scene_test.py SKELGI OUT_DIR. Standard library only.
"""
import os
import struct
import subprocess
import sys


def run(args, expect_rc=0):
    p = subprocess.run(args, capture_output=True, text=True, timeout=300)
    print("$", " ".join(args), "->", p.returncode)
    print(p.stderr, end="")
    if p.returncode != expect_rc:
        sys.exit(f"exit code {p.returncode}, expected {expect_rc}")
    return p


def warning_lines(stderr, fragment):
    return [l for l in stderr.splitlines() if l.startswith("skelgi: warning: ") and fragment in l]


def pfm_max(path):
    with open(path, "rb") as f:
        data = f.read()
    header_end = 0
    for _ in range(3):
        header_end = data.index(b"\n", header_end) + 1
    w, h = map(int, data.split(b"\n")[1].split())
    values = struct.unpack(f"<{3 * w * h}f", data[header_end:header_end + 12 * w * h])
    return max(values)


def main():
    skelgi, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    quad = os.path.join(out, "quad.obj")
    with open(quad, "w") as f:
        f.write("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3 4\n")

    lit = run([skelgi, "render", quad, "--out", f"{out}/lit.png", "--pfm", f"{out}/lit.pfm", "--width", "32", "--height", "32",
               "--view", "direct", "--force"])
    assert len(warning_lines(lit.stderr, "quad.obj: no lights: added a white point light at the camera")) == 1, "light warning"
    assert len(warning_lines(lit.stderr, "quad.obj: no camera: using the default one")) == 1, "camera warning"
    assert len([l for l in lit.stderr.splitlines() if "no lights" in l]) == 1, "one no-lights line"
    assert pfm_max(f"{out}/lit.pfm") > 0.0, "the default light lights the quad"

    dark = run([skelgi, "render", quad, "--out", f"{out}/dark.png", "--pfm", f"{out}/dark.pfm", "--width", "32", "--height", "32",
                "--no-default-light", "--force"])
    assert len(warning_lines(dark.stderr, "quad.obj: no lights: rendering it unlit (--no-default-light)")) == 1
    assert pfm_max(f"{out}/dark.pfm") == 0.0, "no light: black"

    named = run([skelgi, "render", quad, "--out", f"{out}/n.png", "--camera", "front"], expect_rc=1)
    assert "no camera named 'front' (the scene has no cameras" in named.stderr

    view = run([skelgi, "view", quad, "--headless", "--out", f"{out}/view", "--width", "24", "--height", "16", "--force"])
    assert len(warning_lines(view.stderr, "no lights: added a white point light")) == 1
    assert len([n for n in os.listdir(f"{out}/view") if n.endswith(".png")]) == 6
    eye = run([skelgi, "view", quad, "--headless", "--out", f"{out}/eye", "--width", "24", "--height", "16", "--force",
               "--eye", "0,0,3", "--target", "0,0,0"])
    assert not warning_lines(eye.stderr, "no camera"), "--eye is the camera"
    assert any("command_line" in n for n in os.listdir(f"{out}/eye")), os.listdir(f"{out}/eye")

    compare = run([skelgi, "compare", quad, "--sample", "8"], expect_rc=1)
    lines = [l for l in compare.stderr.splitlines() if l.strip()]
    assert len(lines) == 1 and lines[0].startswith("skelgi: error: ") and "no lights: every reference value would be 0" in lines[0]
    assert "add a light" in lines[0]

    bench = run([skelgi, "bench", quad, "--res", "16", "--runs", "1", "--json"])
    assert len(warning_lines(bench.stderr, "no lights: the lights and frame_ms sections are skipped")) == 1
    assert '"skipped"' in bench.stdout

    info = run([skelgi, "info", quad])
    assert len(warning_lines(info.stderr, "quad.obj: no lights")) == 1
    print("ok")


if __name__ == "__main__":
    main()
