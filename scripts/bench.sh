#!/usr/bin/env bash
# Median of several `tsl bench` runs per device (each run is itself a median of steps).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${RUNS:-5}
cargo build --release -q
for device in ndarray flex; do
  for _ in $(seq "$runs"); do ./target/release/tsl bench --device "$device" --json; done
done
