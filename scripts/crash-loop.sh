#!/usr/bin/env bash
# The crash loop for longer (docs/reliability.md): KILLS SIGKILLs (default 200) of the
# server at random moments while a scripted station and the simulated Panda work runs,
# then the log checked. Prints the counts; fails on any problem found. CRASH_SEED=N draws
# the same moments again. The server is the release build (made first); the harness is the
# test binary.
set -euo pipefail
cd "$(dirname "$0")/.."

kills="${1:-200}"
cargo build --release --bin tandem
CRASH_KILLS="$kills" TANDEM_BIN="$PWD/target/release/tandem" \
    cargo test --test suite crash_loop::many -- --ignored --nocapture --test-threads=1
