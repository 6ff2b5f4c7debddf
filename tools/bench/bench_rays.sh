#!/bin/sh
# Rays per second of the one-ray loop (--single-rays) and the stream loop, side by side: the same 16
# points (every 12th of each stored reference in docs/accuracy/), the same samples, runs alternating.
# Usage: tools/reference/bench_rays.sh [path/to/skelgi] [spp]   (from the repository root)
set -eu
B=${1:-build/default/bin/skelgi}
SPP=${2:-32768}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for pair in builtin:two-rooms,two-rooms tests/scenes/corridor.json,corridor tests/scenes/veach-door.json,veach-door; do
  scene=${pair%,*}; name=${pair#*,}
  python3 -c "
import json
d = json.load(open('docs/accuracy/compare-$name.json'))
for p in d['points'][::12][:16]: print(','.join(str(v) for v in p['p'] + p['n']) + ',' + p['name'])
" > "$TMP/$name.csv"
  for rep in 1 2 3; do
    for mode in single stream; do
      flag=""; [ $mode = single ] && flag="--single-rays"
      "$B" reference "$scene" --points "$TMP/$name.csv" --spp "$SPP" --threads 2 $flag --json 2>/dev/null |
        python3 -c "import json, sys; d = json.load(sys.stdin); print('$name $mode $rep', round(d['seconds'], 3), d['rays'], round(d['mrays_per_s'], 2))"
    done
  done
done
