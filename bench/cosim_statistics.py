#!/usr/bin/env python3
"""Co-simulated statistics against the Ljapunov predictions, for h = 1e-3, 1e-4, 1e-5.

Runs the two FMUs through `cosim` (noise only, unbalance off) and compares the sample
variance of the disc displacements y_d1..y_d4 with two predictions from `diagnose export`:
the continuous closed loop's stationary covariance P (Eq. 21), and the exact stationary
covariance of the sampled-data loop at communication step h (`--sampled-step h`), which
the master reproduces bit for bit. Their difference is the co-simulation's
discretization error, noise-free; the sample variances scatter around the sampled
prediction with the Bartlett standard error computed from the export's lagged
correlations R(k) (the test tests/python/test_cosim_statistics.py asserts both).

    python bench/cosim_statistics.py [--duration 100]

Columns (mean over the four discs, relative to the continuous variance unless said):
  exact        sampled-loop prediction vs continuous (exact discretization error)
  cosim        co-simulated sample variance vs continuous
  cosim/exact  co-simulated sample variance vs the sampled-loop prediction
  SE           Bartlett standard error of one disc's sample variance, relative
  max|z|       largest |sample - sampled prediction| / SE over the discs

Needs `cargo xtask fmu` and `cargo build --release -p cosim -p diagnose`.
"""

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SPACING_S = 1e-3  # recorded sample spacing (correlation time ~40 ms: little is lost)
MAX_LAG_S = 2.0  # R(k)^2 of the slowest pole (-6.6 1/s) has decayed to ~e^-26
DISCS = ["d1_y", "d2_y", "d3_y", "d4_y"]


def export(tmp: Path, h: float, decimation: int):
    """(R(k) of d1_y..d4_y [k, 4, 4], continuous covariance of d1_y..d4_y)."""
    out = tmp / f"export{h:g}"
    lags = round(MAX_LAG_S / (decimation * h))
    subprocess.run([str(ROOT / "target/release/diagnose"), "export", "--out", str(out), "--format", "npy",
                    "--sampled-step", repr(h), "--lags", str(lags), "--lag-stride", str(decimation)],
                   check=True, capture_output=True)
    names = json.loads((out / "metadata.json").read_text())["sampled_loop"]["signals"]
    idx = [names.index(d) for d in DISCS]
    r = np.load(out / "R_sampled.npy").reshape(lags + 1, len(names), len(names))[:, idx][:, :, idx]
    c = np.load(out / "C_signals.npy")[idx]
    return r, c @ np.load(out / "P.npy") @ c.T


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=100.0)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    print(f"# T = {args.duration:g} s per step size (first 1 s dropped), samples every {SPACING_S:g} s")
    print(f"{'h [s]':>7} {'exact':>11} {'cosim':>11} {'cosim/exact':>12} {'SE':>8} {'max|z|':>7}")
    for h in [1e-3, 1e-4, 1e-5]:
        dec = max(1, round(SPACING_S / h))
        r, cont = export(tmp, h, dec)
        exact = np.diag(r[0])
        case = tmp / f"h{h:g}.toml"
        case.write_text(f"""
[defaults]
step_s = {h!r}
duration_s = {args.duration!r}
format = "csv"
decimation = {dec}
record = {json.dumps(DISCS)}
[defaults.plant]
d1_mass_eccentricity_kg_m = 0.0
d2_mass_eccentricity_kg_m = 0.0
d3_mass_eccentricity_kg_m = 0.0
d4_mass_eccentricity_kg_m = 0.0
[[scenario]]
name = "stat"
seed = 7
""")
        subprocess.run([str(ROOT / "target/release/cosim"), "run", str(case), "--out", str(tmp / f"out{h:g}")],
                       check=True, cwd=ROOT, capture_output=True)
        data = np.loadtxt(tmp / f"out{h:g}" / "stat.csv", delimiter=",", skiprows=1)
        y = data[data[:, 0] >= 1.0, 1:5]
        n = y.shape[0]
        var = np.mean(y**2, axis=0)  # zero-mean process: the biased R(0) estimator Bartlett's formula is for
        rk = np.stack([r[:, i, i] for i in range(4)])
        se = np.sqrt(2.0 * (rk[:, 0] ** 2 + 2.0 * np.sum(rk[:, 1:] ** 2, axis=1)) / n)
        cvar = np.diag(cont)
        print(f"{h:7.0e} {np.mean(exact / cvar - 1):+11.3e} {np.mean(var / cvar - 1):+11.3e} "
              f"{np.mean(var / exact - 1):+12.3e} {np.mean(se / exact):8.2%} {np.max(np.abs(var - exact) / se):7.2f}")


if __name__ == "__main__":
    main()
