#!/usr/bin/env bash
# Record formats (issue 12, item 5): bytes per recorded value and diagnose's
# read throughput for the CSV, the JSON MCAP and the binary (ROS 2 CDR) MCAP
# of the demo's campaign (scenarios/paper.toml, every case), read whole by
# `diagnose`'s readers, the three in turns within each round.
# Goals: binary MCAP <= 8.5 bytes per value, read >= 5x faster than the CSV.
#
#   cargo xtask fmu && cargo build --release -p cosim
#   DURATION=10 ROUNDS=5 bash bench/record_formats.sh
set -euo pipefail
cd "$(dirname "$0")/.."
target=${CARGO_TARGET_DIR:-$(pwd)/target}
work=${WORK:-/tmp/record-formats}
duration=${DURATION:-10}
rounds=${ROUNDS:-5}
cosim=$target/release/cosim
mkdir -p "$work"
if [ ! -f "$work/cdr/paper-s3-near-right.mcap" ]; then
  "$cosim" run scenarios/paper.toml --out "$work/cdr" --duration "$duration" --format both --mcap-encoding cdr >"$work/cosim.log" 2>&1 || { tail "$work/cosim.log"; exit 1; }
  "$cosim" run scenarios/paper.toml --out "$work/json" --duration "$duration" --format mcap --mcap-encoding json >"$work/cosim.log" 2>&1 || { tail "$work/cosim.log"; exit 1; }
fi
cargo run --release -q -p diagnose --example bench_read -- --rounds "$rounds" \
  "csv:$work/cdr:csv" "json-mcap:$work/json:mcap" "cdr-mcap:$work/cdr:mcap"
