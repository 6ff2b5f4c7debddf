#!/bin/sh
# `--node-spacing` of skelgi estimate, compare and sweep (docs/accuracy.md "Node spacing"): the value
# reaches the skeleton build (the node count changes with it, and matches `skelgi skeleton`), it is echoed
# in the outputs, and a value that is not a finite number >= 0 is refused with exit 1 and a clear message.
# usage: node_spacing_test.sh SKELGI SOURCE_DIR OUT_DIR
set -u
S=$1
R=$2
O=$3
pts=$R/tests/cli/two_rooms_points.csv
ref=$R/docs/accuracy/compare-two-rooms.json
mkdir -p "$O"
fails=0
check() {
    if eval "$1"; then echo "ok: $2"; else echo "FAILED: $2"; fails=$((fails + 1)); fi
}
# The integer after "KEY": in a JSON text on stdin (first occurrence).
key() { grep -o "\"$1\": [0-9.e+-]*" | head -1 | sed 's/.*: //'; }
# expect_error FRAGMENT CMD...: exit code 1 and a "skelgi: error: ...FRAGMENT..." line on stderr.
expect_error() {
    e=$1
    shift
    m=$("$@" 2>&1 >/dev/null)
    rc=$?
    test $rc -eq 1 && echo "$m" | grep -q "^skelgi: error: .*$e"
}

est() { "$S" estimate builtin:two-rooms --points "$pts" --res 48 --heuristic backward --json "$@"; }
e0=$(est --node-spacing 0) || fails=$((fails + 1))
e2=$(est --node-spacing 2) || fails=$((fails + 1))
n0=$(echo "$e0" | key graph_nodes)
n2=$(echo "$e2" | key graph_nodes)
echo "estimate res 48: spacing 0 -> $n0 nodes, spacing 2 -> $n2 nodes"
check 'test -n "$n0" && test -n "$n2" && test "$n0" -gt "$n2"' "estimate: spacing 0 gives more nodes than spacing 2"
check 'test "$(echo "$e0" | key node_spacing)" = 0.0 && test "$(echo "$e2" | key node_spacing)" = 2.0' \
    "estimate: options.node_spacing echoed"
sk0=$("$S" skeleton builtin:two-rooms --res 48 --cpu-voxelizer --node-spacing 0 --json | key graph_nodes)
check 'test "$sk0" = "$n0"' "estimate spacing 0 has the node count of skelgi skeleton --node-spacing 0 ($sk0)"

c0=$("$S" compare builtin:two-rooms --reference "$ref" --res 48 --no-probes --node-spacing 0 --json) || fails=$((fails + 1))
cd=$("$S" compare builtin:two-rooms --reference "$ref" --res 48 --no-probes --json) || fails=$((fails + 1))
skd=$("$S" skeleton builtin:two-rooms --res 48 --cpu-voxelizer --json | key graph_nodes)
check 'test "$(echo "$c0" | key graph_nodes)" = "$n0"' "compare spacing 0: same nodes as estimate"
check 'test "$(echo "$cd" | key graph_nodes)" = "$skd"' "compare default: the node count of skelgi skeleton's default ($skd)"
check 'echo "$c0" | grep -q "\"node_spacing\": 0.0,*$" && echo "$c0" | grep -q "\"distinct_nodes_read\": [1-9]"' \
    "compare: options.node_spacing and distinct_nodes_read echoed"
check '! echo "$c0" | grep -q "\"probes+direct\""' "compare --no-probes leaves the probes out"

rm -f "$O/sweep.csv" "$O/sweep.svg" "$O/headline.md"
"$S" sweep builtin:two-rooms --reference "$ref" --res 24 --spp-list 1 --node-spacing 0.5 --out "$O" --force >/dev/null 2>&1 ||
    fails=$((fails + 1))
check 'grep -q "node spacing 0.5" "$O/headline.md"' "sweep: the spacing is written into headline.md"

for bad in -1 -0.25 nan inf; do
    check "expect_error 'node-spacing' \"\$S\" estimate builtin:two-rooms --points \"\$pts\" --node-spacing $bad" "estimate refuses $bad"
    check "expect_error 'node-spacing' \"\$S\" compare builtin:two-rooms --reference \"\$ref\" --node-spacing $bad" "compare refuses $bad"
    check "expect_error 'node-spacing' \"\$S\" sweep builtin:two-rooms --reference \"\$ref\" --out \"\$O\" --force --node-spacing $bad" "sweep refuses $bad"
done
# Not a number at all: CLI11's own message, exit 1.
check 'm=$("$S" compare builtin:two-rooms --reference "$ref" --node-spacing abc 2>&1 >/dev/null); test $? -eq 1 && echo "$m" | grep -q node-spacing' \
    "compare refuses abc"
echo "$fails failure(s)"
test $fails -eq 0
