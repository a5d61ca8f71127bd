"""Stationary statistics of a co-simulation against the sampled loop's exact prediction.

Issue 4: the master reproduces the sampled-data loop (plant FMU stepped exactly, currents
held over the step, discretized controller) bit for bit, so the sample variances of the
disc displacements it records must match `diagnose export --sampled-step H`'s exact
discrete stationary covariance within their Bartlett standard error, computed from that
export's lagged correlations. The continuous loop's P (the Ljapunov oracle, Eq. 21) is what
the sampled loop tends to as H shrinks: its error must fall monotonically over
H = 1e-3, 1e-4, 1e-5 s, and at 1e-3 s it must be far outside the noise of the estimate.
"""

import json

import numpy as np

import _cosim
from diagnose_bin import diagnose

DURATION_S = 60.0
BURN_IN_S = 1.0  # slowest closed-loop pole -6.6 1/s: the variance has settled to e^-13
SPACING_S = 1e-3  # recorded sample spacing (cosim decimation)
MAX_LAG_S = 2.0  # R(k)^2 has decayed to ~e^-26 by then
DISPLACEMENTS = [f"d{d}_{axis}" for axis in "yz" for d in range(1, 5)]


def exported(tmp_path, h, lags=0, stride=1, ordering="gauss-seidel"):
    """(signal names, R(k) array [k, m, m], continuous covariance of the same signals)."""
    out = tmp_path / f"export-{h:g}-{ordering}"
    diagnose("export", "--out", str(out), "--format", "npy", "--sampled-step", repr(h),
             "--lags", str(lags), "--lag-stride", str(stride), "--ordering", ordering)
    meta = json.loads((out / "metadata.json").read_text())["sampled_loop"]
    assert meta["step_s"] == h and meta["ordering"] == ordering
    names = meta["signals"]
    c = np.load(out / "C_signals.npy")
    r = np.load(out / "R_sampled.npy").reshape(lags + 1, len(names), len(names))
    cont = c @ np.load(out / "P.npy") @ c.T
    return names, r, cont


def bartlett_variance_se(r, i, n):
    """Standard error of (1/n) sum x_j^2 for a zero-mean Gaussian series with
    autocorrelation r[k, i, i] (Bartlett 1946): var = (2/n) sum_{|k|<=K} R(k)^2."""
    rk = r[:, i, i]
    return np.sqrt(2.0 * (rk[0] ** 2 + 2.0 * np.sum(rk[1:] ** 2)) / n)


def cosim_displacements(tmp_path, h, decimation, ordering="gauss-seidel"):
    case = _cosim.scenario(tmp_path / f"stat-{h:g}-{ordering}.toml", step_s=h, duration_s=DURATION_S, format="csv",
                           decimation=decimation, seed=7, record=DISPLACEMENTS, ordering=ordering,
                           plant={f"d{d}_mass_eccentricity_kg_m": 0.0 for d in range(1, 5)})
    out = tmp_path / f"out-{h:g}-{ordering}"
    _cosim.run("run", case, "--out", out)
    names, data = _cosim.read_csv(next(out.glob("*.csv")))
    keep = data[:, 0] >= BURN_IN_S
    return names, data[keep, 1:]


def disc_block_error(names, r0, cont):
    idx = [names.index(s) for s in DISPLACEMENTS]
    block = np.ix_(idx, idx)
    return np.linalg.norm(r0[block] - cont[block]) / np.linalg.norm(cont[block])


def z_scores(tmp_path, h, ordering="gauss-seidel"):
    """{signal: (z against the sampled loop, z against the continuous loop)} of the
    co-simulated variances, and the exact sampled-loop error against the continuous P."""
    decimation = round(SPACING_S / h)
    names, r, cont = exported(tmp_path, h, lags=round(MAX_LAG_S / SPACING_S), stride=decimation, ordering=ordering)
    rec_names, y = cosim_displacements(tmp_path, h, decimation, ordering)
    n = y.shape[0]
    z = {}
    for col, name in enumerate(rec_names):
        i = names.index(name)
        est = float(np.mean(y[:, col] ** 2))  # zero-mean process: the biased R(0) estimator
        exact, continuous = r[0, i, i], cont[i, i]
        se = bartlett_variance_se(r, i, n)
        z[name] = ((est - exact) / se, (est - continuous) / se)
        print(f"h = {h:g} {ordering} {name}: sample {est:.4e} m^2, sampled loop {exact:.4e} ({z[name][0]:+.2f} SE), "
              f"continuous {continuous:.4e} ({z[name][1]:+.2f} SE), SE {se / exact:.2%}")
    return z, disc_block_error(names, r[0], cont)


def test_cosimulated_variances_match_the_exact_sampled_loop_not_the_continuous_one(tmp_path):
    errors = {}
    for h in (1e-3, 1e-4):
        z, errors[h] = z_scores(tmp_path, h)
        for name, (z_exact, z_cont) in z.items():
            assert abs(z_exact) < 4.0, (h, name, z_exact)
            if h == 1e-3:
                # The discretization error is far outside the estimate's noise here.
                assert abs(z_cont) > 10.0, (h, name, z_cont)
    names, r, cont = exported(tmp_path, 1e-5)
    errors[1e-5] = disc_block_error(names, r[0], cont)
    print("exact sampled-loop error against the continuous P:", {f"{h:g}": f"{e:.3e}" for h, e in errors.items()})
    assert errors[1e-3] > errors[1e-4] > errors[1e-5], errors


def test_jacobi_ordering_matches_its_own_sampled_loop(tmp_path):
    # At 5e-4 s the Jacobi loop (controller a step behind) is still stable but
    # d1/d4 vary ~40 % more than in the continuous loop.
    z, _ = z_scores(tmp_path, 5e-4, ordering="jacobi")
    for name, (z_exact, z_cont) in z.items():
        assert abs(z_exact) < 4.0, (name, z_exact)
    for name in ("d1_y", "d4_y", "d1_z", "d4_z"):
        assert abs(z[name][1]) > 10.0, (name, z[name][1])
