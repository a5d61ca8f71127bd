#!/usr/bin/env python3
"""Peer benchmark: rotor-core's linalg against scipy on the same 80x80 matrices.

One command prints `op rust_us scipy_us ratio ratio_min` per operation:

    python3 bench/linalg_scipy.py                    # builds the timing example first
    python3 bench/linalg_scipy.py --rounds 9 --ops expm_80,rotor_expm_80
    python3 bench/linalg_scipy.py --no-build         # reuse the built binary
    python3 bench/linalg_scipy.py --exe /tmp/old_linalg_timing   # A/B an older build

Interleaved timing: the machine is shared (CI, other jobs), so Rust and scipy
are timed alternately in the same window rather than one after the other.
Each round times every op once on each side, back to back: the release
example `rotor-core/examples/linalg_timing.rs` (about `--budget` seconds,
the median of 5 repeats, JSON on stdout) and scipy's timeit with the same
scheme and budget; which side goes first alternates so that a load drift
hits both alike. Per op the table shows the medians over rounds of each
side's time, the median over rounds of the per-round ratio (the figure to
quote) and its minimum (how much a single round can flatter Rust).
`--exe OLD_BINARY` times another build of the example, for before/after.

Both sides time the very same matrices: the example (like the criterion
bench `cargo bench -p rotor-core --bench linalg`, which stays the tool for
Rust-only profiling) writes bench/data/*.txt (%.17e, exact round trip) from
its deterministic generators, and this script reads them back.

Sign conventions differ: ours solves A X + X A^T + Q = 0, scipy's
solve_continuous_lyapunov(a, q) solves A X + X A^T = q, so scipy gets -Q.
ratio = rust_us / scipy_us (< 1 means Rust is faster).
"""

import argparse
import json
import os
import subprocess
import sys
import time
import timeit
from pathlib import Path

# The Rust side is single-threaded; time scipy the same way unless told
# otherwise (must be set before numpy loads OpenBLAS).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg as sl  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
H = 1e-4  # must match H in rotor-core/examples/linalg_timing.rs and benches/linalg.rs
OPS = ["expm_80", "lyap_c_80", "lyap_d_80", "van_loan_80", "rotor_expm_80", "rotor_lyap_c_72"]
REPEATS = 5  # per op and round, as in the example


def target_dir() -> Path:
    out = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=ROOT, check=True, capture_output=True, text=True,
    ).stdout
    return Path(json.loads(out)["target_directory"])


def van_loan(a, q, h):
    n = a.shape[0]
    m = np.block([[-a, q], [np.zeros((n, n)), a.T]]) * h
    f = sl.expm(m)
    phi = f[n:, n:].T
    qd = phi @ f[:n, n:]
    return phi, 0.5 * (qd + qd.T)


def scipy_cases() -> dict:
    data = ROOT / "bench" / "data"
    a = np.loadtxt(data / "a80.txt")
    q = np.loadtxt(data / "q80.txt")
    phi, qd = van_loan(a, q, H)
    ah = a * H
    af80h = np.loadtxt(data / "rotor_af80.txt") * H
    a72 = np.loadtxt(data / "rotor_a72.txt")
    q72 = np.loadtxt(data / "rotor_q72.txt")
    return {
        "expm_80": lambda: sl.expm(ah),
        "lyap_c_80": lambda: sl.solve_continuous_lyapunov(a, -q),
        "lyap_d_80": lambda: sl.solve_discrete_lyapunov(phi, qd),
        "van_loan_80": lambda: van_loan(a, q, H),
        "rotor_expm_80": lambda: sl.expm(af80h),
        "rotor_lyap_c_72": lambda: sl.solve_continuous_lyapunov(a72, -q72),
    }


def scipy_round(cases: dict, ops: list, budget: float) -> dict:
    """Same scheme as the example: calibrate on budget/10, then the median
    of REPEATS timings of budget/REPEATS each, in microseconds per call."""
    res = {}
    for op in ops:
        fn = cases[op]
        t0, calls = time.perf_counter(), 0
        while time.perf_counter() - t0 < budget / 10 or calls < 2:
            fn()
            calls += 1
        per_call = (time.perf_counter() - t0) / calls
        number = max(1, int(np.ceil(budget / REPEATS / per_call)))
        ts = timeit.Timer(fn).repeat(repeat=REPEATS, number=number)
        res[op] = float(np.median(ts)) / number * 1e6
    return res


def rust_round(exe: Path, ops: list, budget: float) -> dict:
    out = subprocess.run([str(exe), str(budget), ",".join(ops)], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--no-build", action="store_true", help="do not (re)build the timing example")
    ap.add_argument("--rounds", type=int, default=7, help="interleaved rounds (default 7)")
    ap.add_argument("--budget", type=float, default=0.3, help="seconds per op, side and round (default 0.3)")
    ap.add_argument("--exe", type=Path, help="time this linalg_timing binary (e.g. an older build, for A/B)")
    ap.add_argument("--ops", default=",".join(OPS), help="comma-separated subset of " + ",".join(OPS))
    args = ap.parse_args()
    ops = args.ops.split(",")
    bad = [o for o in ops if o not in OPS]
    if bad or args.rounds < 1 or not args.budget > 0:
        print(f"linalg_scipy.py: bad --ops {bad}, --rounds {args.rounds} or --budget {args.budget}",
              file=sys.stderr)
        return 2

    if not args.no_build and args.exe is None:
        subprocess.run(["cargo", "build", "--release", "-p", "rotor-core", "--example", "linalg_timing"],
                       cwd=ROOT, check=True)
    exe = args.exe or target_dir() / "release" / "examples" / "linalg_timing"
    if not exe.exists():
        print(f"{exe} missing: run without --no-build", file=sys.stderr)
        return 1
    # one short Rust run first: it (re)writes bench/data, which scipy reads
    rust_round(exe, ops[:1], 0.01)
    cases = scipy_cases()

    rust, py = {op: [] for op in ops}, {op: [] for op in ops}
    for k in range(args.rounds):
        for i, op in enumerate(ops):
            sides = [(rust, lambda: rust_round(exe, [op], args.budget)),
                     (py, lambda: scipy_round(cases, [op], args.budget))]
            if (k + i) % 2:
                sides.reverse()
            for store, run in sides:
                store[op].append(run()[op])

    threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    print(f"# numpy {np.__version__}, scipy {scipy.__version__}, OPENBLAS_NUM_THREADS={threads}; "
          f"h = {H}; {args.rounds} interleaved rounds of {args.budget} s per op and side")
    print(f"{'op':<16} {'rust_us':>10} {'scipy_us':>10} {'ratio':>7} {'min':>7}")
    for op in ops:
        r, s = np.array(rust[op]), np.array(py[op])
        ratios = r / s
        print(f"{op:<16} {np.median(r):>10.1f} {np.median(s):>10.1f} "
              f"{np.median(ratios):>7.3f} {ratios.min():>7.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
