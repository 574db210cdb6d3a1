#!/usr/bin/env bash
# The test suite's fuzz targets (tests/fuzz/) run for longer: MINUTES in all (default 10),
# shared evenly among the targets. Prints how many inputs each target tried; the whole
# output goes to target/fuzz.log. A failure names the target and the smallest input found.
# FUZZ_RELEASE=1 builds the test binary optimised (more inputs a minute, a longer build).
set -euo pipefail
cd "$(dirname "$0")/.."

minutes="${1:-10}"
targets=11
seconds=$(( minutes * 60 / targets ))
profile=()
if [ "${FUZZ_RELEASE:-0}" = 1 ]; then
    profile=(--release)
fi

echo "fuzzing ${targets} targets for ${seconds} s each (${minutes} min)"
status=0
FUZZ_SECONDS="$seconds" cargo test "${profile[@]}" --test suite fuzz:: -- --nocapture --test-threads=1 \
    > target/fuzz.log 2>&1 || status=$?
# A target's count may follow its test's name on the same line (the test runner's output).
grep -oE "fuzz [^:]+: [0-9]+ inputs in [0-9.]+ s|^test result.*|^    fuzz::.*|panicked: .*|^input: .*" \
    target/fuzz.log || true
exit "$status"
