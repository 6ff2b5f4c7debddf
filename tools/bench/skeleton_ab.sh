#!/bin/bash
# Before/after comparison of the skeleton library on one scene, side by side under the same load.
#   tools/bench/skeleton_ab.sh OLD_COMMIT BUILD_DIR SCENE RES ROUNDS [hash]
# Builds tools/bench/skeleton_probe.cpp twice into /tmp/skeleton_ab: against skeleton/ as of OLD_COMMIT
# (exported with `git archive`, the working tree is not touched) and against the working tree's
# skeleton/; both link BUILD_DIR's scene library (run `cmake --build BUILD_DIR --target skelgi_scene`
# first). Then runs them interleaved (old, new, old, new, ...) ROUNDS times and prints each run.
# REUSE=1 skips the two builds (the probes of the previous call are run again).
set -euo pipefail
old=$1 build=$2 scene=$3 res=$4 rounds=$5 mode=${6:-}
root=$(cd "$(dirname "$0")/../.." && pwd)
work=/tmp/skeleton_ab
mkdir -p "$work/old"
git -C "$root" archive "$old" skeleton | tar -x -C "$work/old"
libs=("$root/$build/engine/scene/libskelgi_scene.a" /usr/lib/x86_64-linux-gnu/libtinyobjloader.so.2rc10
      /usr/lib/x86_64-linux-gnu/libtinygltf.so.2.7.0 -lstb -lfmt -lpthread)
probe() {  # $1 source root of skeleton/, $2 output
    # Every skeleton/ source: the build reaches into most of them (the node surfaces, the visibility
    # walks), and a list of exclusions went stale as it grew.
    local srcs=("$1"/skeleton/*.cpp)
    g++ -std=c++20 -O2 -g -DNDEBUG -I"$1" -I"$root" "$root/tools/bench/skeleton_probe.cpp" \
        "$root/engine/pipeline/scene_grid.cpp" "$root"/util/*.cpp "${srcs[@]}" "${libs[@]}" -o "$2"
}
if [ "${REUSE:-0}" != 1 ]; then
    probe "$work/old" "$work/probe_old" &
    pid=$!
    probe "$root" "$work/probe_new"
    wait "$pid"
fi
export SKELGI_SHARED_SCENES=${SKELGI_SHARED_SCENES:-$root/../shared/scenes}
for r in $(seq 1 "$rounds"); do
    for b in old new; do
        echo "== $b"
        "$work/probe_$b" "$scene" "$res" $mode
    done
done
