#!/usr/bin/env bash
# A short libFuzzer run of every scene-loader target (the fuzz preset: clang, ASan + UBSan + LeakSanitizer):
#   bash tests/fuzz/run_fuzz.sh [SECONDS_PER_TARGET (default 20)] [BUILD_DIR (default build/fuzz)]
# Each target starts from a fresh copy of the checked-in corpus for its format (tests/corpus: the seeds and
# the malformed cases), so every run explores from the same place. Fails on the first crash, sanitizer
# report, leak, timeout (-timeout 5 s per input) or input over 1 GiB of memory; the input that did it is
# left in BUILD_DIR/fuzz-artifacts/. Prints executions and coverage per target.
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds=${1:-20}
build=${2:-build/fuzz}
case $seconds in '' | *[!0-9]*) echo "run_fuzz.sh: seconds per target must be a whole number, got '$seconds'" >&2; exit 2 ;; esac
command -v clang++ > /dev/null || { echo "run_fuzz.sh: clang++ not found (tools/setup.sh installs it)" >&2; exit 1; }

mkdir -p "$build"
cmake --preset fuzz -B "$build" > "$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" --target fuzz_obj fuzz_gltf fuzz_glb fuzz_json -j2

artifacts=$build/fuzz-artifacts
mkdir -p "$artifacts"
report=()
for format in obj gltf glb json; do
    corpus=$build/fuzz-corpus/$format
    rm -rf "$corpus" && mkdir -p "$corpus"
    cp tests/corpus/seeds/*."$format" "$corpus"/
    for f in tests/corpus/cases/*."$format"; do cp "$f" "$corpus/case-${f##*/}"; done  # a case may share a seed's name
    log=$build/fuzz-$format.log
    echo "run_fuzz.sh: fuzz_$format for $seconds s from $(ls "$corpus" | wc -l) inputs (log $log)"
    rc=0
    "$build/bin/fuzz_$format" -max_total_time="$seconds" -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 \
        -artifact_prefix="$artifacts/$format-" "$corpus" > "$log" 2>&1 || rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2) || true  # none if it died while starting
    report+=("fuzz_$format: ${runs:-?} executions, ${edges:-?} coverage edges, exit $rc")
    if [ $rc -ne 0 ]; then
        tail -60 "$log"
        echo "run_fuzz.sh: fuzz_$format FAILED (exit $rc); the input is in $artifacts/" >&2
        printf 'run_fuzz.sh: %s\n' "${report[@]}"
        exit 1
    fi
done
printf 'run_fuzz.sh: %s\n' "${report[@]}"
