#!/bin/sh
# Our planner against OR-Tools CP-SAT on the benchmark's makespan instances, side by side
# (benches/README.md). Not part of the test suite. OR-Tools comes from PyPI into a virtual
# environment of its own, target/cpsat-venv (or $CPSAT_VENV), made on first use.
#
#   benches/cpsat.sh [SEEDS [TIMEOUT_SECONDS [WORKERS [FAMILY]]]]   (defaults 5 60 2)
set -eu
repo=$(cd "$(dirname "$0")/.." && pwd)
venv=${CPSAT_VENV:-$repo/target/cpsat-venv}
if ! "$venv/bin/python" -c "import ortools" 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet "ortools==9.15.6755"
fi
tandem=$repo/target/release/tandem
[ -x "$tandem" ] || (cd "$repo" && cargo build --release)
cd "$repo/benches"
exec "$venv/bin/python" cpsat_bench.py "$tandem" "${1:-5}" "${2:-60}" "${3:-2}" ${4:+"$4"}
