#!/usr/bin/env python3
"""Error versus record budget N for the irradiance cache's three placements.

Runs `skelgi icache SCENE --records N --placement P --json` for every scene, N and placement, writes one
CSV row per run and an SVG plot (relative L2 error versus N, log-log, one panel per scene), and a PNG of
the plot when rsvg-convert is installed. The reference image of each scene is traced once and reused
through --reference (the command checks that it was made for the same view and samples).

    tools/plot/icache_sweep.py --skelgi build/icache/bin/skelgi --work build/icache/sweep \
        --csv docs/icache/error_vs_records.csv --svg docs/icache/error_vs_records.svg
"""
import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

SCENES = ["tests/scenes/corridor.json", "tests/scenes/veach-door.json", "builtin:two-rooms"]
PLACEMENTS = ["ward", "uniform", "skeleton"]
COLOURS = {"ward": "#d62728", "uniform": "#7f7f7f", "skeleton": "#1f77b4"}
FIELDS = ["scene", "placement", "records", "relative_l2", "mean_relative", "ssim", "ms", "reference_noise", "error"]


def slug(scene):
    return os.path.splitext(os.path.basename(scene.replace("builtin:", "")))[0]


def run(args, scene, placement, n):
    out = os.path.join(args.work, f"{slug(scene)}-{placement}-{n}.png")
    cmd = [args.skelgi, "icache", scene, "--records", str(n), "--placement", placement, "--width", str(args.width),
           "--height", str(args.height), "--record-spp", str(args.record_spp), "--reference-spp",
           str(args.reference_spp), "--reference", os.path.join(args.work, f"{slug(scene)}-reference.pfm"),
           "--out", out, "--json", "--force"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    row = {"scene": scene, "placement": placement, "records": n}
    if p.returncode != 0:
        row["error"] = (p.stderr.strip().splitlines() or [f"exit code {p.returncode}"])[-1]
        print(f"  {slug(scene)} {placement} {n}: FAILED: {row['error']}", file=sys.stderr)
        return row
    j = json.loads(p.stdout)
    for k in FIELDS[3:-1]:
        row[k] = j[k]
    row["records"] = j["records"]
    print(f"  {slug(scene)} {placement} {n}: relative_l2 {j['relative_l2']:.4f} ssim {j['ssim']:.4f} "
          f"{j['ms']:.0f} ms", file=sys.stderr)
    return row


def svg_plot(rows, path):
    scenes = [s for s in SCENES if any(r["scene"] == s for r in rows)]
    pw, ph, ml, mb, mt = 300, 240, 55, 40, 30
    width, height = len(scenes) * (pw + ml) + 20, ph + mb + mt + 30
    good = [r for r in rows if not r.get("error")]
    ns = [r["records"] for r in good] or [1, 10]
    es = [r["relative_l2"] for r in good if r["relative_l2"] > 0] or [0.1, 1]
    x0, x1 = math.log10(min(ns)) - 0.1, math.log10(max(ns)) + 0.1
    y0, y1 = math.floor(math.log10(min(es)) * 4) / 4, math.ceil(math.log10(max(es)) * 4) / 4
    if y1 <= y0:
        y1 = y0 + 0.25
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" '
           f'font-size="11"><rect width="100%" height="100%" fill="white"/>']
    for k, scene in enumerate(scenes):
        ox = 20 + k * (pw + ml) + ml
        X = lambda n: ox + (math.log10(n) - x0) / (x1 - x0) * pw
        Y = lambda e: mt + ph - (math.log10(e) - y0) / (y1 - y0) * ph
        out.append(f'<rect x="{ox}" y="{mt}" width="{pw}" height="{ph}" fill="none" stroke="black"/>')
        out.append(f'<text x="{ox + pw / 2}" y="{mt - 8}" text-anchor="middle" font-weight="bold">{slug(scene)}</text>')
        for dec in range(math.ceil(x0), math.floor(x1) + 1):
            x = X(10 ** dec)
            out.append(f'<line x1="{x}" y1="{mt}" x2="{x}" y2="{mt + ph}" stroke="#ddd"/>')
            out.append(f'<text x="{x}" y="{mt + ph + 14}" text-anchor="middle">{10 ** dec}</text>')
        t = y0
        while t <= y1 + 1e-9:
            y = Y(10 ** t)
            out.append(f'<line x1="{ox}" y1="{y}" x2="{ox + pw}" y2="{y}" stroke="#eee"/>')
            out.append(f'<text x="{ox - 4}" y="{y + 4}" text-anchor="end">{10 ** t:.3g}</text>')
            t += 0.25
        out.append(f'<text x="{ox + pw / 2}" y="{mt + ph + 30}" text-anchor="middle">records N</text>')
        noise = [r["reference_noise"] for r in good if r["scene"] == scene]
        if noise and noise[0] > 0 and y0 <= math.log10(noise[0]) <= y1:
            y = Y(noise[0])
            out.append(f'<line x1="{ox}" y1="{y}" x2="{ox + pw}" y2="{y}" stroke="black" stroke-dasharray="4 3"/>')
            out.append(f'<text x="{ox + pw - 4}" y="{y - 4}" text-anchor="end">reference noise</text>')
        for p in PLACEMENTS:
            pts = sorted((r["records"], r["relative_l2"]) for r in good if r["scene"] == scene and r["placement"] == p)
            if not pts:
                continue
            d = " ".join(f"{X(n):.1f},{Y(e):.1f}" for n, e in pts)
            out.append(f'<polyline points="{d}" fill="none" stroke="{COLOURS[p]}" stroke-width="2"/>')
            for n, e in pts:
                out.append(f'<circle cx="{X(n):.1f}" cy="{Y(e):.1f}" r="3" fill="{COLOURS[p]}"/>')
    out.append(f'<text x="{20 + ml - 40}" y="{mt + ph / 2}" transform="rotate(-90 {20 + ml - 40} {mt + ph / 2})" '
               f'text-anchor="middle">relative L2 error</text>')
    lx = 20 + ml
    for i, p in enumerate(PLACEMENTS):
        out.append(f'<rect x="{lx + i * 110}" y="{height - 16}" width="12" height="4" fill="{COLOURS[p]}"/>')
        out.append(f'<text x="{lx + i * 110 + 16}" y="{height - 11}">{p}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def markdown_table(rows, path):
    """Relative L2 (SSIM) per scene and N, one column per placement; the best relative L2 in bold."""
    lines = ["| scene | N | " + " | ".join(PLACEMENTS) + " | reference noise |",
             "|---|---|" + "---|" * len(PLACEMENTS) + "---|"]
    for scene in SCENES:
        ns = sorted({r["records"] for r in rows if r["scene"] == scene})
        for n in ns:
            cells, best = {}, None
            for p in PLACEMENTS:
                r = next((r for r in rows if r["scene"] == scene and r["placement"] == p and r["records"] == n), None)
                if r is None:
                    cells[p] = "-"
                elif r.get("error"):
                    cells[p] = "failed"
                else:
                    cells[p] = r
                    if best is None or r["relative_l2"] < best:
                        best = r["relative_l2"]
            out = []
            for p in PLACEMENTS:
                r = cells[p]
                if isinstance(r, str):
                    out.append(r)
                    continue
                v = f"{r['relative_l2']:.4f}"
                out.append((f"**{v}**" if r["relative_l2"] == best else v) + f" ({r['ssim']:.3f})")
            noise = next((r["reference_noise"] for r in rows if r["scene"] == scene and not r.get("error")), "")
            lines.append(f"| {slug(scene)} | {n} | " + " | ".join(out) + f" | {noise:.3f} |" if noise != ""
                         else f"| {slug(scene)} | {n} | " + " | ".join(out) + " | |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--skelgi", default="build/icache/bin/skelgi")
    ap.add_argument("--work", default="build/icache/sweep", help="images and reference caches go here")
    ap.add_argument("--csv", required=True)
    ap.add_argument("--svg", required=True)
    ap.add_argument("--markdown", help="also write the table as Markdown here")
    ap.add_argument("--scenes", nargs="*", default=SCENES)
    ap.add_argument("--placements", nargs="*", default=PLACEMENTS)
    ap.add_argument("--records", nargs="*", type=int, default=[100, 300, 1000, 3000, 10000])
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--height", type=int, default=120)
    ap.add_argument("--record-spp", type=int, default=256)
    ap.add_argument("--reference-spp", type=int, default=1024)
    ap.add_argument("--append", action="store_true", help="keep the CSV's rows for runs not repeated here")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    rows = []
    if args.append and os.path.exists(args.csv):
        with open(args.csv) as f:
            for r in csv.DictReader(f):
                r["records"] = int(r["records"])
                for k in FIELDS[3:-1]:
                    r[k] = float(r[k]) if r.get(k) else 0.0
                rows.append(r)
    def write_csv():
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=FIELDS)
            w.writeheader()
            for r in rows:
                w.writerow({k: r.get(k, "") for k in FIELDS})

    for scene in args.scenes:
        for p in args.placements:
            for n in args.records:
                rows = [r for r in rows if not (r["scene"] == scene and r["placement"] == p and r["records"] == n)]
                rows.append(run(args, scene, p, n))
                write_csv()  # after every run, so an interrupted sweep keeps what it measured
    svg_plot(rows, args.svg)
    if args.markdown:
        markdown_table(rows, args.markdown)
    if shutil.which("rsvg-convert"):
        subprocess.run(["rsvg-convert", args.svg, "-o", os.path.splitext(args.svg)[0] + ".png"], check=True)


if __name__ == "__main__":
    main()
