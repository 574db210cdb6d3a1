#!/usr/bin/env bash
# The soak (docs/reliability.md; not in CI): CELLS cells (default 100), each with the
# simulated Panda and a scripted station, working runs for MINUTES minutes (default 10).
# Prints runs, events, errors, the server's RSS and open file descriptors at the start,
# every minute and after, and Done-to-next-instruction latency p50/p99 at the stations,
# split into the server's part and the robot's. SOAK_THINK_MS: the operator's think time
# before each press (default 500). The server is the release build (made first).
set -euo pipefail
cd "$(dirname "$0")/.."

cells="${1:-100}"
minutes="${2:-10}"
cargo build --release --bin tandem
SOAK_CELLS="$cells" SOAK_MINUTES="$minutes" TANDEM_BIN="$PWD/target/release/tandem" \
    cargo test --test suite soak:: -- --ignored --nocapture --test-threads=1
