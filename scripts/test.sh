#!/usr/bin/env bash
# The whole test suite, as CI runs it. Installs what the tests need first, so it passes on a
# machine that has only the Rust toolchain.
set -euo pipefail
cd "$(dirname "$0")/.."

rustup component add rustfmt clippy >/dev/null 2>&1 || true

# The browser tests drive Debian's Chromium through chromedriver.
if [ ! -x /usr/bin/chromium ] || [ ! -x /usr/bin/chromedriver ]; then
    apt-get update && apt-get install -y --no-install-recommends chromium chromium-driver
fi

# The MQTT tests start Debian's mosquitto on a loopback port (docs/plant.md).
if [ ! -x /usr/sbin/mosquitto ]; then
    apt-get update && apt-get install -y --no-install-recommends mosquitto
fi

# A full disk shows up as a linker's bus error; say up front how much room there is.
echo "disk free for target/: $(df -h . | awk 'NR == 2 {print $4}')"

# Incremental caches only help rebuilds; a clean run would write them for nothing.
export CARGO_INCREMENTAL=0
# A failing test names its file and line; a backtrace of the async helpers would push that
# message out of the part of the log a reader sees first.
export RUST_BACKTRACE=0

cargo fmt --all -- --check
cargo clippy --all-targets --locked -- -D warnings
cargo test --all-targets --locked
