#!/usr/bin/env python3
"""What the heuristics' near-light clamp would give if a node's surfaces were taken at the distance the
voxel->node map really puts them, instead of one maximal-ball radius away. Point-light scenes only: there
the backward node value is exactly I / d^2 (d = max(d_all, maxball)), so d is recovered from the value
and replaced by max(d, rms distance from the node to the sampled points that read it).

Usage (from the repository root, after `skelgi compare SCENE ... --json > REF.json`):
  tools/reference/clamp_study.py SKELGI SCENE REF.json RES
It runs `skelgi estimate` on REF's points for the nodes and the exact direct term, and prints the
factor-error median and p90 of backward and backward+direct, as they are and with the map's distance.
"""
import json, math, os, subprocess, sys, tempfile

def lum(e): return 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2]

def quantile(v, q):
    v = sorted(v)
    pos = q * (len(v) - 1)
    lo = int(math.floor(pos)); hi = min(lo + 1, len(v) - 1)
    return v[lo] if math.isinf(v[hi]) or lo == hi else v[lo] + (pos - lo) * (v[hi] - v[lo])

def factor(e, r):
    if e == r: return 1.0
    if e <= 0 or r <= 0: return math.inf
    return max(e / r, r / e)

def main():
    skelgi, scene, ref_path, res = sys.argv[1:5]
    ref = json.load(open(ref_path))
    pts = [p for p in ref['points'] if p['class'] != 'unlit']
    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, 'points.csv')
        with open(csv, 'w') as f:
            for i, p in enumerate(pts): f.write(','.join(map(str, p['p'] + p['n'])) + f',p{i}\n')
        run = lambda terms: json.loads(subprocess.run(
            [skelgi, 'estimate', scene, '--points', csv, '--res', res, '--heuristic', 'backward', '--terms', terms,
             '--json'], check=True, capture_output=True, text=True).stdout)
        node_only, with_direct = run('heuristic'), run('direct+indirect')
        sk_dir = os.path.join(tmp, 'sk')
        subprocess.run([skelgi, 'skeleton', scene, '--res', res, '--out', sk_dir], check=True, capture_output=True)
        sk = json.load(open(os.path.join(sk_dir, 'skeleton.json')))
    info = json.loads(subprocess.run([skelgi, 'info', scene, '--json'], check=True, capture_output=True, text=True).stdout)
    lights = info['lights']
    if len(lights) != 1 or lights[0]['type'] != 'point': sys.exit('clamp_study: one point light only')
    I = lum(lights[0]['intensity'])
    pos = sk['positions']
    node_pos = lambda n: pos[n] if isinstance(pos[0], list) else pos[3 * n:3 * n + 3]
    est = node_only['points']
    by_node = {}
    for p, e in zip(pts, est):
        if e.get('node') is not None: by_node.setdefault(e['node'], []).append(math.dist(p['p'], node_pos(e['node'])))
    rms = {n: math.sqrt(sum(d * d for d in ds) / len(ds)) for n, ds in by_node.items()}
    rows = {'backward': [], 'backward (map distance)': [], 'backward+direct': [], 'backward+direct (map distance)': []}
    for p, e, ed in zip(pts, est, with_direct['points']):
        r = lum(p['reference']['E'])
        node_e = lum(e['backward']['E'])
        new_e = node_e
        if node_e > 0 and e.get('node') is not None:
            d = math.sqrt(I / node_e)
            new_e = I / max(d, rms[e['node']]) ** 2
        direct = lum(ed['backward']['E']) - node_e  # estimate's exact direct term (direct+indirect minus the node value)
        rows['backward'].append(factor(node_e, r))
        rows['backward (map distance)'].append(factor(new_e, r))
        rows['backward+direct'].append(factor(node_e + direct, r))
        rows['backward+direct (map distance)'].append(factor(new_e + direct, r))
    print(f'{scene} res {res}: {len(pts)} points, {len(by_node)} nodes read, point light I = {I:.4g}')
    for k, v in rows.items(): print(f'  {k:32s} median {quantile(v, 0.5):.3g}  p90 {quantile(v, 0.9):.3g}')

main()
