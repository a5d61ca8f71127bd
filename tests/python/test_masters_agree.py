"""The closed loop of the two FMUs under four masters (fmpy, libcosim, ecos and
the model core itself), compared step by step.

1. fmpy_master (Gauss-Seidel and Jacobi, t_k = k h) against the model core's
   own `SampledLoop` (fmu-rotor/examples/plant_reference.rs --loop): the
   master is anchored to rotor_core before it is used as the reference.
2. libcosim (FMI 2), programmatic and from an SSP, and ecos (FMI 2 and FMI 3),
   programmatic and from an SSP, against fmpy_master with the same exchange
   order (both tools are Jacobi) and the same clock (masters.py explains how
   each tool computes t and h): bit-identical.
3. How close the clocks are to each other: the same Jacobi loop with the
   three clocks agrees to ~1e-12 without force noise; with noise it does not
   (see test_noise_realization_is_continuous_in_the_step_size).

Signals: the four bearing sensors [m] and the four currents [A] after each of
2000 steps of 1e-4 s (0.2 s), force noise (seed 5) and sensor noise on.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

import fmpy_master as M
import ssp_fixture

N, H = 2000, 1e-4
PLANT = {"noise_seed": 5, "sensor_noise_m2_s": 1e-14}
SIGNALS = M.SENSORS + M.CURRENTS
MASTERS_PY = str(M.ROOT / "tests" / "python" / "masters.py")


def rel_diff(a, b):
    """max over signals of max_k |a - b| / max_k |b|."""
    return max(float(np.max(np.abs(a[s] - b[s])) / np.max(np.abs(b[s]))) for s in SIGNALS)


def bit_identical(a, b):
    return all(np.array_equal(np.asarray(a[s]).view(np.uint64), np.asarray(b[s]).view(np.uint64)) for s in SIGNALS)


_fmpy_cache = {}


def fmpy_run(version, ordering, clock, params=None):
    params = PLANT if params is None else params
    key = (version, ordering, clock, json.dumps(params, sort_keys=True))
    if key not in _fmpy_cache:
        _fmpy_cache[key] = M.closed_loop(version, N, H, ordering, clock, plant_params=params)
    return _fmpy_cache[key]


def external(master, version, tmp_path, ssp=None, params=None):
    params = PLANT if params is None else params
    out = tmp_path / f"{master}_{version}.npz"
    cmd = [sys.executable, MASTERS_PY, master, "--fmi", version[-1], "--steps", str(N), "--h", repr(H),
           "--plant-params", json.dumps(params), "--out", str(out)]
    if ssp is not None:
        cmd += ["--ssp", str(ssp)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{master} {version} exited with {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


# ---------------------------------------------------------------- fmpy master vs the core


@pytest.mark.parametrize("ordering", ["gauss-seidel", "jacobi"])
def test_fmpy_master_equals_the_core_sampled_loop(reference_binary, tmp_path, ordering):
    out = tmp_path / "loop.txt"
    args = [str(reference_binary), "--rotor", str(M.ROOT / "rotors" / "default.toml"), "--output", str(out),
            "--loop", ordering, "--steps", str(N), "--h", repr(H),
            "--set", f"noise.seed={PLANT['noise_seed']}", "--set", f"noise.sensor_noise_m2_s={PLANT['sensor_noise_m2_s']}"]
    r = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    ref = np.loadtxt(out)
    core = {s: ref[:, i] for i, s in enumerate(SIGNALS)}
    for version in ("fmi2", "fmi3"):
        got = fmpy_run(version, ordering, "kh")
        print(f"fmpy {version} {ordering} vs SampledLoop: rel diff {rel_diff(got, core):.3e}, "
              f"bit-identical {bit_identical(got, core)}")
        assert bit_identical(got, core), f"{version}: rel diff {rel_diff(got, core):.3e}" + M.stale_hint(version)
    # Bounded vibration (unbalance + noise) and a live controller.
    assert np.max(np.abs(ref[:, :4])) < 1e-4 and np.max(np.abs(ref[:, 4:])) > 1e-4


def test_orderings_differ():
    """A master with the other exchange order is detected."""
    gs, ja = fmpy_run("fmi2", "gauss-seidel", "kh"), fmpy_run("fmi2", "jacobi", "kh")
    d = rel_diff(ja, gs)
    print(f"Jacobi vs Gauss-Seidel: rel diff {d:.3e}")
    assert d > 1e-3


# ---------------------------------------------------------------- libcosim


@pytest.fixture(scope="module")
def ssp_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("ssp")
    return {v: ssp_fixture.write_ssp(d / f"loop_{v}.ssp", v, PLANT) for v in ("fmi2", "fmi3")}


@pytest.mark.parametrize("source", ["programmatic", "ssp"])
def test_libcosim_equals_fmpy_jacobi_with_its_clock(tmp_path, ssp_files, source):
    got = external("libcosim", "fmi2", tmp_path, ssp_files["fmi2"] if source == "ssp" else None)
    assert abs(got["t"][0] - N * H) < 1e-12
    ref = fmpy_run("fmi2", "jacobi", "ns")
    print(f"libcosim ({source}) vs fmpy Jacobi/ns-clock: rel diff {rel_diff(got, ref):.3e}, "
          f"bit-identical {bit_identical(got, ref)}")
    assert bit_identical(got, ref), f"rel diff {rel_diff(got, ref):.3e}" + M.stale_hint("fmi2")


# ---------------------------------------------------------------- ecos


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("source", ["programmatic", "ssp"])
def test_ecos_equals_fmpy_jacobi_with_its_clock(tmp_path, ssp_files, version, source):
    got = external("ecos", version, tmp_path, ssp_files[version] if source == "ssp" else None)
    assert abs(got["t"][0] - N * H) < 1e-12
    ref = fmpy_run(version, "jacobi", "sum")
    print(f"ecos {version} ({source}) vs fmpy Jacobi/sum-clock: rel diff {rel_diff(got, ref):.3e}, "
          f"bit-identical {bit_identical(got, ref)}")
    assert bit_identical(got, ref), f"rel diff {rel_diff(got, ref):.3e}" + M.stale_hint(version)


def test_ecos_parameters_reach_the_fmu(tmp_path):
    """Without the parameter set (seed 1, no sensor noise) ecos computes another trajectory."""
    got = external("ecos", "fmi2", tmp_path, params={})
    assert rel_diff(got, fmpy_run("fmi2", "jacobi", "sum")) > 1e-3
    assert bit_identical(got, fmpy_run("fmi2", "jacobi", "sum", params={}))


# ---------------------------------------------------------------- the clocks


def test_clocks_agree_without_force_noise():
    """Same loop, three clocks: t_k = k h, accumulated, libcosim's nanoseconds."""
    quiet = {"noise_intensity_n2_s": 0.0, "sensor_noise_m2_s": 0.0}
    kh = fmpy_run("fmi2", "jacobi", "kh", quiet)
    d_sum = rel_diff(fmpy_run("fmi2", "jacobi", "sum", quiet), kh)
    d_ns = rel_diff(fmpy_run("fmi2", "jacobi", "ns", quiet), kh)
    print(f"no noise, Jacobi: accumulated clock vs k*h {d_sum:.3e}, ns clock vs k*h {d_ns:.3e}")
    assert d_sum < 1e-11 and d_ns < 1e-11


def test_accumulated_clock_agrees_with_noise():
    """ecos's accumulated t passes the same h every step: only cos(Omega t) sees the clock."""
    d = rel_diff(fmpy_run("fmi2", "jacobi", "sum"), fmpy_run("fmi2", "jacobi", "kh"))
    print(f"noise on, Jacobi: accumulated clock vs k*h {d:.3e}")
    assert d < 1e-11


def test_noise_realization_is_continuous_in_the_step_size():
    """libcosim keeps time in integer nanoseconds, so its h is one ulp off now and then; the
    noise factor is a pivoted Cholesky factor of Qd(h) (discrete.rs, `noise_factor`), a
    continuous function of h, so the realization must not change."""
    d = rel_diff(fmpy_run("fmi2", "jacobi", "ns"), fmpy_run("fmi2", "jacobi", "kh"))
    print(f"noise on, Jacobi: ns clock vs k*h {d:.3e}")
    assert d < 1e-9
