#!/usr/bin/env bash
# The whole test run: the README's test command, and what .ci/run calls.
#   1 setup  tools/setup.sh (fails if a package is missing and cannot be installed)
#   2 asan   the asan preset (AddressSanitizer + UndefinedBehaviorSanitizer, -O1 -g1): build everything and
#            run the whole CTest suite in it (the only full build: a sanitizer build is a superset check of
#            the plain one, and building twice is what made this command slow)
#   3 tsan   the tsan preset (ThreadSanitizer, -O1 -g1): build the async job's and the walkthrough's tests
#            (and the skelgi binary they drive), run the tests labelled `tsan`
#   4 fuzz   a short libFuzzer run per scene loader (tests/fuzz/run_fuzz.sh; SKELGI_FUZZ_SECONDS, default 10,
#            0 skips the stage)
# Stops at the first stage that fails, with its exit code; prints every stage's wall and CPU time.
set -euo pipefail
cd "$(dirname "$0")/.."

fuzz_seconds=${SKELGI_FUZZ_SECONDS:-10}
summary=()
total_start=$SECONDS

stage() {
    local name=$1 command=$2 start=$SECONDS rc=0
    echo "=== test.sh: stage $name: $command"
    # CPU time next to wall time: on a shared or loaded machine it is the figure that carries over.
    local TIMEFORMAT="=== test.sh: stage $name: %0R s wall, %0U s user + %0S s system CPU"
    time bash -euo pipefail -c "$command" || rc=$?
    local took=$((SECONDS - start))
    summary+=("$(printf '%-8s %5d s  %s' "$name" "$took" "$([ $rc -eq 0 ] && echo ok || echo "FAILED (exit $rc)")")")
    if [ $rc -ne 0 ]; then
        echo "=== test.sh: stage $name FAILED (exit $rc) after $took s"
        printf '  %s\n' "${summary[@]}"
        exit $rc
    fi
    echo "=== test.sh: stage $name passed in $took s"
}

stage setup "bash tools/setup.sh"
stage asan "cmake --preset asan && cmake --build --preset asan -j2 && ctest --preset asan"
stage tsan "cmake --preset tsan && cmake --build --preset tsan -j2 --target job_tests viewer_tests skelgi && ctest --preset tsan"
if [ "$fuzz_seconds" != 0 ]; then
    stage fuzz "bash tests/fuzz/run_fuzz.sh $fuzz_seconds"
fi
echo "=== test.sh: all stages passed in $((SECONDS - total_start)) s"
printf '  %s\n' "${summary[@]}"
