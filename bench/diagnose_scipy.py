#!/usr/bin/env python3
"""Peer benchmark of issue 5: diagnose's correlations and LM training against numpy/scipy.

One command per benchmark, each printing `op rust scipy ratio` (ratio = rust / peer,
< 1 means Rust is faster), both sides measured in the same run on the same data:

    python3 bench/diagnose_scipy.py corr     # 1e6 samples x 16 signals, lags 0..200
    python3 bench/diagnose_scipy.py lm       # a Table 3 network trained by LM
    python3 bench/diagnose_scipy.py          # both

corr: `diagnose/examples/bench_corr.rs` writes the record once (raw little-endian
f64, samples x signals, target/bench-data/corr_<n>x<m>.f64), times the streaming
FFT correlator (`diagnose::corr::Correlator`, what `diagnose correlate` runs) on
it after reading it, and writes its estimates. The peer, on the same file and the
same pairs: subtract the means, one real FFT per signal (zero-padded to a fast
length >= n + max_lag, so the circular correlation is exact), then per pair
irfft(conj(A) B)[:max_lag+1] / (n - k): unbiased, means removed, the defaults.
Both numpy.fft and scipy.fft are timed; the faster is the peer. Pairs `all`
(16 x 16 ordered pairs, as `diagnose correlate --signals` does) and `table3`
(the 22 pairs Table 3 needs, on 14 of the signals). Checked: max |rust - peer|
/ max |peer| <= 1e-10 per pair.

lm: `diagnose/examples/bench_lm.rs` builds the problem (Table 3 network A1 at the
defaults: 5 inputs -> 10 -> 10 sigmoid -> 1 linear; 4 runs x 100 lags = 400
samples, z-scored; synthetic smooth curves), exports x.npy, y.npy, w0.npy (Mlp's
flat order: per layer W row-major out x in, then b) and times our LM (no
validation, max_iter 300) with a trace of (time, mse) after each accepted step.
scipy.optimize.least_squares(method="lm") (MINPACK lmder) gets the same
residuals and the analytic Jacobian (vectorised numpy backpropagation), the same
initial weights, default tolerances; its residual calls are traced the same way.
Row lm_to_rust_final: the time of our 300 iterations (the training default)
against scipy's time to first reach the same MSE (its residuals stop it there).
Row lm_to_scipy_converged (--full, ~2 min): scipy to convergence (default
tolerances) against the time our LM (run up to --full-max-iter) first reaches
scipy's final MSE. Times are medians over repeats; iterations, Jacobians and
residual evaluations are printed for both.

OPENBLAS_NUM_THREADS=1 (the Rust side is single-threaded).
"""

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.fft  # noqa: E402
from scipy.optimize import least_squares  # noqa: E402
from scipy.special import expit  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def target_dir() -> Path:
    out = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"], cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return Path(json.loads(out)["target_directory"])


def build(example: str):
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "diagnose", "--example", example], cwd=ROOT, check=True)
    return target_dir() / "release" / "examples" / example


def median(v):
    return float(np.median(np.asarray(v, dtype=float)))


# ---------------------------------------------------------------- correlation


def peer_corr(x, pairs, max_lag, fft):
    """Unbiased, mean-removed R_ab(k) = E{a(t) b(t+k)}, k = 0..max_lag, of the columns of x."""
    n = x.shape[0]
    nfft = scipy.fft.next_fast_len(n + max_lag, real=True)
    xc = x - x.mean(axis=0)
    spec = fft.rfft(xc.T, n=nfft, axis=-1)
    norm = 1.0 / (n - np.arange(max_lag + 1))
    out = np.empty((len(pairs), max_lag + 1))
    for p, (a, b) in enumerate(pairs):
        out[p] = fft.irfft(np.conj(spec[a]) * spec[b], n=nfft)[: max_lag + 1] * norm
    return out


def bench_corr(args) -> int:
    exe = build("bench_corr")
    n, m, lag = args.samples, args.signals, args.max_lag
    data_dir = target_dir() / "bench-data"
    data_dir.mkdir(exist_ok=True)
    path = data_dir / f"corr_{n}x{m}.f64"
    if not path.exists() or path.stat().st_size != 8 * n * m:
        subprocess.run([str(exe), "write", str(path), "--samples", str(n), "--signals", str(m)], check=True)
    x = np.fromfile(path, dtype="<f8").reshape(n, m)
    rows = []
    for kind in ["all", "table3"]:
        out = data_dir / f"corr_{kind}_rust.f64"
        res = json.loads(subprocess.run([str(exe), "run", str(path), "--signals", str(m), "--max-lag", str(lag), "--pairs", kind, "--repeat", str(args.repeat), "--out", str(out)], check=True, capture_output=True, text=True).stdout)
        pairs = [tuple(p) for p in res["pairs"]]
        rust = np.fromfile(out, dtype="<f8").reshape(len(pairs), lag + 1)
        peers = {}
        for name, mod in [("numpy.fft", np.fft), ("scipy.fft", scipy.fft)]:
            ts = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                ref = peer_corr(x, pairs, lag, mod)
                ts.append(time.perf_counter() - t0)
            err = max(np.max(np.abs(rust[p] - ref[p])) / np.max(np.abs(ref[p])) for p in range(len(pairs)))
            peers[name] = (median(ts), err)
        best = min(peers, key=lambda k: peers[k][0])
        rows.append((f"corr_{kind}_{len(pairs)}pairs", res["median_s"], peers[best][0], best, max(e for _, e in peers.values())))
    print(f"# corr: {n} samples x {m} signals, lags 0..{lag}, unbiased, means removed; median of {args.repeat}; numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"{'op':<22} {'rust_s':>8} {'peer_s':>8} {'ratio':>6}  peer       max_rel_diff")
    ok = True
    for op, r, s, best, err in rows:
        print(f"{op:<22} {r:>8.3f} {s:>8.3f} {r / s:>6.2f}  {best:<10} {err:.1e}")
        ok &= err <= 1e-10
    if not ok:
        print("MISMATCH: rust and peer differ by more than 1e-10 relative", file=sys.stderr)
    return 0 if ok else 1


# ----------------------------------------------------------------------- LM


class Net:
    """The MLP of diagnose/src/nn/mlp.rs, vectorised over samples."""

    def __init__(self, sizes, x, y):
        self.sizes, self.x, self.y = sizes, x, y
        self.shapes = []
        off = 0
        for ni, no in zip(sizes[:-1], sizes[1:]):
            self.shapes.append((off, ni, no))
            off += no * ni + no
        self.p = off

    def layers(self, w):
        return [(w[o : o + ni * no].reshape(no, ni), w[o + ni * no : o + ni * no + no]) for o, ni, no in self.shapes]

    def forward(self, w):
        acts = [self.x]
        lw = self.layers(w)
        for k, (wm, b) in enumerate(lw):
            z = acts[-1] @ wm.T + b
            acts.append(expit(z) if k + 1 < len(lw) else z)
        return acts, lw

    def residual(self, w):
        return self.forward(w)[0][-1][:, 0] - self.y

    def jacobian(self, w):
        acts, lw = self.forward(w)
        n = self.x.shape[0]
        jac = np.empty((n, self.p))
        delta = np.ones((n, 1))
        for k in range(len(lw) - 1, -1, -1):
            o, ni, no = self.shapes[k]
            inp = acts[k]
            jac[:, o : o + ni * no] = (delta[:, :, None] * inp[:, None, :]).reshape(n, ni * no)
            jac[:, o + ni * no : o + ni * no + no] = delta
            if k > 0:
                delta = (delta @ lw[k][0]) * inp * (1.0 - inp)
        return jac


def first_time_below(trace, target):
    """(time, index) of the first trace entry with mse <= target."""
    for i, e in enumerate(trace):
        if e[1] <= target:
            return e[0], i
    return float("nan"), None


class Reached(Exception):
    pass


def scipy_lm(net, w0, target=None):
    """least_squares(method="lm") from w0; stopped at the first residual call with mse <= target."""
    n = len(net.y)
    trace = []
    t0 = time.perf_counter()

    def fun(w):
        r = net.residual(w)
        mse = float(r @ r) / n
        trace.append((time.perf_counter() - t0, mse))
        if target is not None and mse <= target:
            raise Reached
        return r

    try:
        sol = least_squares(fun, w0, jac=net.jacobian, method="lm")
    except Reached:
        sol = None
    return time.perf_counter() - t0, sol, trace


def run_rust_lm(exe, out, repeat, max_iter):
    cmd = [str(exe), str(out), "--repeat", str(repeat), "--max-iter", str(max_iter)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def bench_lm(args) -> int:
    exe = build("bench_lm")
    out = target_dir() / "bench-data" / "lm"
    res = run_rust_lm(exe, out, args.repeat, args.max_iter)
    x, y, w0 = np.load(out / "x.npy"), np.load(out / "y.npy")[:, 0], np.load(out / "w0.npy")[:, 0]
    net = Net(res["sizes"], x, y)
    n = len(y)
    mse0 = float(np.mean(net.residual(w0) ** 2))
    assert abs(mse0 - res["initial_mse"]) <= 1e-12 * res["initial_mse"], (mse0, res["initial_mse"])
    rep0 = res["repeats"][0]
    assert all(r["train_mse"] == rep0["train_mse"] for r in res["repeats"]), "Rust LM not deterministic"
    r_tot = median([r["total_s"] for r in res["repeats"]])
    # Target 1: where our LM is after max_iter iterations; scipy is stopped there.
    target = rep0["train_mse"]
    s_runs = [scipy_lm(net, w0, target) for _ in range(args.repeat)]
    s_t = median([t for t, _, _ in s_runs])
    s_calls = len(s_runs[0][2])
    print(f"# lm: net {res['sizes']}, {n} samples, {res['params']} weights, initial mse {mse0:.4g}; median of {args.repeat}; scipy {scipy.__version__}, MINPACK lmder, analytic jacobian")
    print(f"# rust: {rep0['iterations']} iterations = jacobians ({rep0['stop']}), {rep0['trace'][-1][2]} error evaluations, final mse {target:.6g}, {r_tot:.3f} s")
    reached = s_runs[0][1] is None
    print(f"# scipy to mse <= {target:.6g}: {'reached' if reached else 'NOT reached, converged first'} at residual call {s_calls}, {s_t:.3f} s")
    rows = [("lm_to_rust_final", r_tot, s_t)]
    if args.full:
        # Target 2: scipy at convergence (default tolerances); ours run long enough to get there.
        t_full, sol, _ = scipy_lm(net, w0)
        s_final = 2.0 * sol.cost / n
        long = run_rust_lm(exe, out, 1, args.full_max_iter)["repeats"][0]
        t_hit, i_hit = first_time_below(long["trace"], s_final)
        hit = f"iteration {long['trace'][i_hit][3]} ({long['trace'][i_hit][2]} evaluations)" if i_hit is not None else f"not reached in {long['iterations']} iterations, final mse {long['train_mse']:.6g}"
        print(f"# scipy to convergence: {sol.njev} jacobians, {sol.nfev} residual calls, status {sol.status} ({sol.message}), final mse {s_final:.6g}, {t_full:.3f} s")
        print(f"# rust to mse <= {s_final:.6g}: {hit}")
        rows.append(("lm_to_scipy_converged", t_hit, t_full))
    print(f"{'op':<22} {'rust_s':>8} {'scipy_s':>8} {'ratio':>6}")
    for op, r, s in rows:
        print(f"{op:<22} {r:>8.3f} {s:>8.3f} {r / s:>6.2f}")
    return 0 if reached else 1


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("which", nargs="?", choices=["corr", "lm", "all"], default="all")
    ap.add_argument("--repeat", type=int, default=3, help="repeats per side (median reported)")
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--signals", type=int, default=16)
    ap.add_argument("--max-lag", type=int, default=200)
    ap.add_argument("--max-iter", type=int, default=300, help="LM iterations of the Rust side (the training default)")
    ap.add_argument("--full", action="store_true", help="also scipy to convergence (about 90 s) against ours to the same loss")
    ap.add_argument("--full-max-iter", type=int, default=5000, help="iteration cap of the Rust side for --full")
    args = ap.parse_args()
    rc = 0
    if args.which in ("corr", "all"):
        rc |= bench_corr(args)
    if args.which in ("lm", "all"):
        rc |= bench_lm(args)
    return rc


if __name__ == "__main__":
    sys.exit(main())
