#!/usr/bin/env python3
"""Tone-maps a colour PFM (as written by `skelgi reference --image`) to an 8-bit sRGB PNG.

Standard library only. Exposure: the image is scaled so that its 95th-percentile luminance maps to 0.8
(or by --scale), then clamped and sRGB-encoded; --log shows log10 luminance instead (for irradiance maps
spanning orders of magnitude)."""
import argparse
import math
import struct
import sys
import zlib


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    parts = data.split(maxsplit=4)
    if parts[0] != b"PF":
        sys.exit(f"{path}: not a colour PFM")
    w, h, scale = int(parts[1]), int(parts[2]), float(parts[3])
    # Find the exact header end: three whitespace-separated tokens after the magic, then one byte.
    pos, tokens = 0, 0
    while tokens < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens += 1
    pos += 1
    fmt = "<" if scale < 0 else ">"
    floats = struct.unpack(fmt + "f" * (w * h * 3), data[pos:pos + w * h * 12])
    rows = [floats[(h - 1 - y) * w * 3:(h - y) * w * 3] for y in range(h)]  # PFM rows run bottom to top
    return w, h, rows


def srgb(c):
    c = min(max(c, 0.0), 1.0)
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def write_png(path, w, h, rgb_rows):
    raw = b"".join(b"\x00" + bytes(row) for row in rgb_rows)
    def chunk(tag, body):
        return struct.pack(">I", len(body)) + tag + body + struct.pack(">I", zlib.crc32(tag + body) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("pfm")
    ap.add_argument("png")
    ap.add_argument("--scale", type=float, help="fixed exposure multiplier")
    ap.add_argument("--log", action="store_true", help="false-colour-free log10 luminance, 5 decades")
    a = ap.parse_args()
    w, h, rows = read_pfm(a.pfm)
    lum = sorted(0.2126 * r[3 * x] + 0.7152 * r[3 * x + 1] + 0.0722 * r[3 * x + 2] for r in rows for x in range(w))
    out = []
    if a.log:
        top = math.log10(max(lum[-1], 1e-30))
        for r in rows:
            line = []
            for x in range(w):
                l = 0.2126 * r[3 * x] + 0.7152 * r[3 * x + 1] + 0.0722 * r[3 * x + 2]
                v = 0.0 if l <= 0 else min(max((math.log10(l) - (top - 5)) / 5, 0.0), 1.0)
                line += [int(255 * v + 0.5)] * 3
            out.append(line)
    else:
        p95 = lum[int(0.95 * (len(lum) - 1))]
        k = a.scale if a.scale else (0.8 / p95 if p95 > 0 else 1.0)
        out = [[int(255 * srgb(k * v) + 0.5) for v in r] for r in rows]
    write_png(a.png, w, h, out)


if __name__ == "__main__":
    main()
