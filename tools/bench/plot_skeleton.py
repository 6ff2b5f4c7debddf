#!/usr/bin/env python3
"""Project a skeleton (skeleton.ply) over its scene's solid voxels (grid.vti) onto a PNG.

Usage: plot_skeleton.py OUT_DIR [--axis y] [--png skeleton_top.png] [--scale 4]
OUT_DIR is what `skelgi skeleton SCENE --out OUT_DIR` wrote. Standard library only (zlib PNG writer).
Background: how many solid voxels lie along the projection axis (darker = more wall); skeleton edges in
red, nodes as small yellow dots; the slab of the grid shown can be limited with --slab LO HI (voxels).
"""
import argparse
import re
import struct
import sys
import zlib


def read_vti_solid(path):
    data = open(path, "rb").read()
    head_end = data.index(b"<AppendedData")
    head = data[:head_end].decode()
    ext = [int(v) for v in re.search(r'WholeExtent="([^"]+)"', head).group(1).split()]
    dims = (ext[1], ext[3], ext[5])
    origin = [float(v) for v in re.search(r'Origin="([^"]+)"', head).group(1).split()]
    spacing = float(re.search(r'Spacing="([^"]+)"', head).group(1).split()[0])
    off = int(re.search(r'Name="solid" format="appended" offset="(\d+)"', head).group(1))
    base = data.index(b"_", head_end) + 1
    (size,) = struct.unpack_from("<Q", data, base + off)
    solid = data[base + off + 8: base + off + 8 + size]
    return dims, origin, spacing, solid


def read_ply(path):
    lines = open(path).read().splitlines()
    nv = ne = 0
    i = 0
    while lines[i] != "end_header":
        if lines[i].startswith("element vertex"):
            nv = int(lines[i].split()[2])
        if lines[i].startswith("element edge"):
            ne = int(lines[i].split()[2])
        i += 1
    i += 1
    verts = [tuple(map(float, lines[i + k].split()[:4])) for k in range(nv)]
    edges = [tuple(map(int, lines[i + nv + k].split()[:2])) for k in range(ne)]
    return verts, edges


def write_png(path, w, h, rgb):
    raw = b"".join(b"\x00" + bytes(rgb[y * w * 3:(y + 1) * w * 3]) for y in range(h))
    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--axis", default="y", choices="xyz")
    ap.add_argument("--png", default=None)
    ap.add_argument("--scale", type=int, default=4)
    ap.add_argument("--slab", type=int, nargs=2, default=None)
    a = ap.parse_args()
    dims, origin, vs, solid = read_vti_solid(a.dir + "/grid.vti")
    verts, edges = read_ply(a.dir + "/skeleton.ply")
    ax = "xyz".index(a.axis)
    u, v = [k for k in range(3) if k != ax]  # image x <- axis u, image y <- axis v (flipped)
    W, H = dims[u], dims[v]
    lo, hi = (a.slab if a.slab else (0, dims[ax]))
    count = [0] * (W * H)
    for z in range(dims[2]):
        for y in range(dims[1]):
            row = (z * dims[1] + y) * dims[0]
            for x in range(dims[0]):
                if solid[row + x]:
                    c = (x, y, z)
                    if lo <= c[ax] < hi:
                        count[c[v] * W + c[u]] += 1
    m = max(count) or 1
    s = a.scale
    w, h = W * s, H * s
    img = bytearray(w * h * 3)
    for j in range(H):
        for i in range(W):
            g = 255 - int(200 * min(1.0, count[j * W + i] / (0.25 * m))) if count[j * W + i] else 255
            for dy in range(s):
                for dx in range(s):
                    p = (((H - 1 - j) * s + dy) * w + i * s + dx) * 3
                    img[p:p + 3] = bytes((g, g, g))
    def to_px(p):
        return ((p[u] - origin[u]) / vs * s, (H - (p[v] - origin[v]) / vs) * s)
    def plot(x, y, col):
        xi, yi = int(x), int(y)
        if 0 <= xi < w and 0 <= yi < h:
            img[(yi * w + xi) * 3:(yi * w + xi) * 3 + 3] = bytes(col)
    for a_, b_ in edges:
        (x0, y0), (x1, y1) = to_px(verts[a_]), to_px(verts[b_])
        n = int(max(abs(x1 - x0), abs(y1 - y0))) + 1
        for k in range(n + 1):
            t = k / n
            plot(x0 + t * (x1 - x0), y0 + t * (y1 - y0), (220, 0, 0))
    for p in verts:
        x, y = to_px(p)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                plot(x + dx, y + dy, (230, 180, 0))
    out = a.png or a.dir + "/skeleton_" + a.axis + ".png"
    write_png(out, w, h, img)
    print(f"{out}: {w}x{h}, {len(verts)} nodes, {len(edges)} edges")


if __name__ == "__main__":
    sys.exit(main())
