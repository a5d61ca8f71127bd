#!/usr/bin/env bash
# Calibration and report wall times (issue 11, item 7):
#   1. `diagnose calibrate` of the default rotor from six 100 s healthy runs
#      (the campaign's healthy-seed1..6, through the FMUs) -- target <= 60 s;
#   2. `diagnose report --train-on-healthy` on the demo's campaign (60 s runs),
#      against an older build of diagnose given as OLD_DIAGNOSE, run in turns
#      (old, new, old, new, ...) so that the ratio holds on a drifting machine
#      -- target new/old <= 2.
#
#   cargo xtask fmu && cargo build --release -p cosim -p diagnose
#   git worktree add /tmp/old 6797d88 && (cd /tmp/old && CARGO_TARGET_DIR=/tmp/old-target cargo build --release -p diagnose)
#   OLD_DIAGNOSE=/tmp/old-target/release/diagnose bash bench/calibration_speed.sh
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}
cosim=$target/release/cosim
new=$target/release/diagnose
work=${WORK:-/tmp/calibration-speed}
rounds=${ROUNDS:-3}
mkdir -p "$work"

long=$work/healthy-100s
if [ ! -f "$long/healthy-seed6.json" ]; then
  "$cosim" run scenarios/paper.toml --out "$long" --only 'healthy-seed*' --duration 100 >/dev/null
fi
runs=()
for k in 1 2 3 4 5 6; do runs+=("$long/healthy-seed$k.csv"); done
echo "calibrate, six 100 s healthy runs ($(nproc) cores):"
for r in $(seq "$rounds"); do
  /usr/bin/time -f "  round $r: %e s wall, %U s user, %M KB peak" \
    "$new" calibrate --healthy "${runs[@]}" --out "$work/calibrated.toml" >/dev/null
done

if [ -n "${OLD_DIAGNOSE:-}" ]; then
  demo=$work/demo-60s
  if [ ! -f "$demo/amb-z4-probe.json" ]; then
    "$cosim" run scenarios/paper.toml --out "$demo" --duration 60 >/dev/null
  fi
  # The old build knows only the cases it can read: the paper's (no AMB faults).
  paper=$work/demo-60s-paper
  mkdir -p "$paper"
  for f in "$demo"/healthy-* "$demo"/paper-*; do ln -sf "$f" "$paper/"; done
  echo "report --train-on-healthy on the demo's campaign (old, then new, in turns):"
  for r in $(seq "$rounds"); do
    o=$( { /usr/bin/time -f "%e" "$OLD_DIAGNOSE" report "$paper" --train-on-healthy --no-plots >/dev/null; } 2>&1 | tail -1)
    n=$( { /usr/bin/time -f "%e" "$new" report "$paper" --train-on-healthy --no-plots >/dev/null; } 2>&1 | tail -1)
    echo "  round $r: old $o s, new $n s, new/old $(python3 -c "print(f'{$n / $o:.2f}')")"
  done
fi
