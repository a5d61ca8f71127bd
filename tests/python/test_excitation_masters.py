"""The controller's test-signal generator under third-party masters: the SSP
archive `cosim ssp` writes for the shipped ISO 14839-3 case
(scenarios/sensitivity.toml, `sensitivity-z1`) run by libcosim (libcosimpy)
and ecos (ecospy), against cosim's own run of that case.

The case as shipped is 20 s long and Gauss-Seidel; libcosim and ecos step
Jacobi-wise (masters.py). The reference is therefore cosim's run of a copy
of the shipped file with `ordering = "jacobi"` and `periods = 2` (3 s): the
same test signal, plant and seed, which the test checks (the copy's SSP
parameter sets are byte for byte the shipped case's). The masters run the
shipped case's archive for 2 s (20000 steps of 1e-4 s).

The generator is a function of the time the master passes (`t_k + h_k`,
docs/excitation.md), and the masters' clocks differ from cosim's `k h` in the
last bits (masters.py): libcosim's integer nanoseconds by about one ulp of t,
ecos's accumulated `t + h` by a growing rounding drift (8.5e-13 s at 2.5 s).
So each master's `injected_z1` is checked two ways: bit for bit against the
controller FMU alone, driven by fmpy on that master's clock (the SSP carried
every parameter, nothing else differs), and against cosim's record, to
1e-12 of its peak for libcosim, and to the bound ecos's drift allows.

Run as a script, this file is the master runner the tests start in a
subprocess (the tools bundle native libraries; a crash must not take pytest
down):

    python tests/python/test_excitation_masters.py libcosim|ecos --ssp X.ssp --steps N --h H \
        --parameter-set NAME --out r.npz
"""

import argparse
import json
import re
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

import _cosim

ROOT = _cosim.ROOT
AXES = ["y1", "y4", "z1", "z4"]
CASE = "sensitivity-z1"
H, STEPS = 1e-4, 20000
CTRL_INTS = ["excitation_kind", "excitation_axis", "excitation_lines", "excitation_seed"]
CTRL_REALS = ["excitation_amplitude_a", "excitation_f_min_hz", "excitation_f_max_hz", "excitation_period_s",
              "current_limit_a"]
SIGNALS = ([f"controller::injected_{a}" for a in AXES] + [f"controller::current_{a}" for a in AXES]
           + [f"plant::bearing_{a}" for a in AXES])
SSV_NS = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"


# ---------------------------------------------------------------- the masters (subprocess side)


def run_libcosim(ssp, steps, h, parameter_set=None):
    """libcosim applies a component's first parameter set (`parameter_set` is unused)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.FATAL)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=int(round(h * 1e9)))
    idx = {s.name.decode(): s.index for s in ex.slave_infos()}
    refs = {role: {v.name.decode(): v.reference for v in ex.slave_variables(i)} for role, i in idx.items()}
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    c, p = idx["controller"], idx["plant"]
    cvr = [refs["controller"][s.split("::")[1]] for s in SIGNALS if s.startswith("controller::")]
    pvr = [refs["plant"][s.split("::")[1]] for s in SIGNALS if s.startswith("plant::")]
    rows = np.empty((steps, len(SIGNALS)))
    for k in range(steps):
        assert ex.step(1), f"libcosim step {k} failed"
        rows[k, :8] = obs.last_real_values(c, cvr)
        rows[k, 8:] = obs.last_real_values(p, pvr)
    ints = obs.last_integer_values(c, [refs["controller"][n] for n in CTRL_INTS])
    reals = obs.last_real_values(c, [refs["controller"][n] for n in CTRL_REALS])
    return rows, dict(zip(CTRL_INTS, ints)), dict(zip(CTRL_REALS, reals)), ex.status().current_time * 1e-9


def run_ecos(ssp, steps, h, parameter_set):
    from ecospy import EcosLib, EcosSimulation, SimulationListener

    EcosLib.set_log_level("warn")
    sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
    rows = []

    class Recorder(SimulationListener):
        def post(self, info):
            rows.append([sim.get_real(s) for s in SIGNALS])

    sim.add_listener("recorder", Recorder())
    assert sim.init(parameter_set=parameter_set)
    sim.step(steps)
    ints = {n: sim.get_integer(f"controller::{n}") for n in CTRL_INTS}
    reals = {n: sim.get_real(f"controller::{n}") for n in CTRL_REALS}
    t = sim.get_time()
    sim.terminate()
    sim.free()
    return np.array(rows), ints, reals, t


def main():
    ap = argparse.ArgumentParser(description="runs an SSP in libcosim or ecos, records the excitation signals")
    ap.add_argument("master", choices=["libcosim", "ecos"])
    ap.add_argument("--ssp", required=True)
    ap.add_argument("--steps", type=int, required=True)
    ap.add_argument("--h", type=float, required=True)
    ap.add_argument("--parameter-set", default=CASE)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    run = run_libcosim if a.master == "libcosim" else run_ecos
    rows, ints, reals, t = run(a.ssp, a.steps, a.h, a.parameter_set)
    np.savez(a.out, rows=rows, t=np.array([t]), ints=json.dumps(ints), reals=json.dumps(reals))


# ---------------------------------------------------------------- helpers (pytest side)


def master(name, ssp, out, steps=STEPS):
    cmd = [sys.executable, __file__, name, "--ssp", str(ssp), "--steps", str(steps), "--h", repr(H),
           "--parameter-set", CASE, "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"{name} exited with {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    with np.load(out) as z:
        return {s: z["rows"][:, i] for i, s in enumerate(SIGNALS)}, json.loads(str(z["ints"])), \
            json.loads(str(z["reals"])), float(z["t"][0])


def clock(kind, n, h=H):
    """(t_k, h_k), k < n, as each master computes them (masters.py, from the tools' sources)."""
    if kind == "kh":  # cosim, rotor_core::SampledLoop
        return [k * h for k in range(n)], [h] * n
    if kind == "sum":  # ecos: t_{k+1} = t_k + h
        t, tk = [], 0.0
        for _ in range(n):
            t.append(tk)
            tk = tk + h
        return t, [h] * n
    if kind == "ns":  # libcosim: integer nanoseconds, h_k = t_{k+1} - t_k in double
        h_ns = int(round(h * 1e9))
        pts = [(k * h_ns) / 1e9 for k in range(n + 1)]
        return pts[:-1], [b - a for a, b in zip(pts[:-1], pts[1:])]
    raise ValueError(kind)


def lone_injected(version, params, n, kind, tmp):
    """`injected_z1` of the controller FMU alone (fmpy, zero displacements: the
    injected current does not depend on them) after each step on a master's clock."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.fmi3 import FMU3Slave

    path = str(_cosim.fmu(int(version[-1]), "AmbController"))
    md = read_model_description(path)
    v = {x.name: x for x in md.modelVariables}
    cls = FMU2Slave if version == "fmi2" else FMU3Slave
    token = md.guid if version == "fmi2" else md.instantiationToken
    f = cls(guid=token, unzipDirectory=extract(path, str(tmp / f"lone_{version}_{kind}")),
            modelIdentifier="AmbController", instanceName="lone")
    f.instantiate()
    if version == "fmi2":
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
    else:
        f.enterInitializationMode(startTime=0.0)
    for name, value in params.items():
        ty = v[name].type
        setter = getattr(f, {"Real": "setReal", "Float64": "setFloat64", "Integer": "setInteger"}.get(ty, f"set{ty}"))
        setter([v[name].valueReference], [float(value) if ty in ("Real", "Float64") else int(value)])
    f.exitInitializationMode()
    get = f.getReal if version == "fmi2" else f.getFloat64
    vr = [v["injected_z1"].valueReference]
    out = np.empty(n)
    for k, (tk, hk) in enumerate(zip(*clock(kind, n))):
        f.doStep(tk, hk)
        out[k] = get(vr)[0]
    f.terminate()
    f.freeInstance()
    return out


def read_ssv(ssp, role):
    """{name: (ssv type, value)} of a component's parameter set in the archive."""
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read(f"resources/{CASE}-{role}.ssv"))
    out = {}
    for p in root.iter(f"{SSV_NS}Parameter"):
        (value,) = list(p)
        ty = value.tag.replace(SSV_NS, "")
        text = value.get("value")
        out[p.get("name")] = (ty, int(text) if ty == "Integer" else float(text))
    return out


def cosim(*args):
    return _cosim.run(*args)


def shipped_case():
    text = (ROOT / "scenarios" / "sensitivity.toml").read_text()
    doc = tomllib.loads(text)
    case = [s for s in doc["scenario"] if s["name"] == CASE]
    assert len(case) == 1
    return text, doc, case[0]


@pytest.fixture(scope="module")
def sensitivity(tmp_path_factory):
    """The shipped case's SSP, and cosim's Jacobi run of the same case (3 s)."""
    d = tmp_path_factory.mktemp("excitation_masters")
    text, _, _ = shipped_case()
    ssp = d / f"{CASE}.ssp"
    cosim("ssp", "--out", ssp, "--campaign", ROOT / "scenarios" / "sensitivity.toml", "--scenario", CASE)
    copy, n_ordering = re.subn(r'(?m)^ordering = "gauss-seidel"$', 'ordering = "jacobi"', text)
    copy, n_periods = re.subn(r"periods = 19\b", "periods = 2", copy)
    assert n_ordering == 1 and n_periods == 4
    (d / "jacobi.toml").write_text(copy)
    cosim("run", d / "jacobi.toml", "--out", d / "out", "--only", CASE)
    copy_ssp = d / "jacobi.ssp"
    cosim("ssp", "--out", copy_ssp, "--campaign", d / "jacobi.toml", "--scenario", CASE)
    names, data = _cosim.read_csv(d / "out" / f"{CASE}.csv")
    sidecar = json.loads((d / "out" / f"{CASE}.json").read_text())
    return {"dir": d, "ssp": ssp, "copy_ssp": copy_ssp, "names": names, "data": data, "sidecar": sidecar}


def cosim_signal(s, name):
    """cosim's recorded column at the master's steps: row j is t = j * decimation * h."""
    _, doc, _ = shipped_case()
    dec = doc["defaults"]["decimation"]
    col = name.replace("controller::injected", "controller.injected").split("::")[-1]
    data = s["data"]
    j = np.arange(1, STEPS // dec + 1)
    assert np.allclose(data[j, 0], j * dec * H, rtol=0, atol=1e-12)
    return j * dec - 1, data[j, 1 + s["names"].index(col)]


def rel(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


# ---------------------------------------------------------------- tests


def test_cosim_ssp_carries_the_excitation_parameters_with_their_types(sensitivity):
    from fmpy import read_model_description

    _, doc, case = shipped_case()
    x = case["excitation"]
    md = read_model_description(str(_cosim.fmu(doc["defaults"]["fmi_version"], "AmbController")))
    types = {v.name: v.type for v in md.modelVariables}
    start = {v.name: v.start for v in md.modelVariables}
    # What the table says, in the FMU's terms (docs/excitation.md, the variable docs).
    want = {
        "excitation_kind": ["off", "multisine", "sweep", "prbs"].index(x["kind"]),
        "excitation_axis": AXES.index(x["axis"]),
        "excitation_lines": x["lines"],
        "excitation_seed": case["seed"],  # the table has no seed: the scenario's
        "excitation_amplitude_a": x["amplitude_a"],
        "excitation_f_min_hz": x["band_hz"][0],
        "excitation_f_max_hz": x["band_hz"][1],
        "excitation_period_s": x["period_s"],
        "current_limit_a": float(start["current_limit_a"]),  # the plant's bias current, not overridden
    }
    got = read_ssv(sensitivity["ssp"], "controller")
    print(f"{CASE}-controller.ssv: {got}")
    assert set(want) <= set(got), set(want) - set(got)
    for name, value in want.items():
        ty = "Real" if types[name] in ("Real", "Float64") else "Integer"
        assert got[name] == (ty, value), (name, got[name], ty, value)
    # The plant's set carries the scenario's seed and its integer mesh parameters.
    plant = read_ssv(sensitivity["ssp"], "plant")
    assert plant["noise_seed"] == ("Integer", case["seed"])
    assert all(plant[k] == ("Integer", v) for k, v in doc["defaults"]["plant"].items())
    # The Jacobi copy is the same test: the same parameter sets, byte for byte.
    with zipfile.ZipFile(sensitivity["ssp"]) as a, zipfile.ZipFile(sensitivity["copy_ssp"]) as b:
        for role in ("controller", "plant"):
            name = f"resources/{CASE}-{role}.ssv"
            assert a.read(name) == b.read(name), name
    # and cosim read the same values back from the FMU in its own run.
    back = sensitivity["sidecar"]["parameters"]["controller"]
    assert {k: back[k] for k in want} == want


def test_libcosim_runs_the_shipped_sensitivity_ssp_as_cosim(sensitivity):
    _, _, case = shipped_case()
    got, ints, reals, t_end = master("libcosim", sensitivity["ssp"], sensitivity["dir"] / "libcosim.npz")
    assert abs(t_end - STEPS * H) < 1e-12
    ssv = read_ssv(sensitivity["ssp"], "controller")
    # What libcosim set is what the SSV says: the Integer (FMI 2 Integer) and Real parameters.
    assert ints == {n: ssv[n][1] for n in CTRL_INTS}, ints
    assert reals == {n: ssv[n][1] for n in CTRL_REALS}, reals
    inj = got["controller::injected_z1"]
    for a in ("y1", "y4", "z4"):
        assert np.all(got[f"controller::injected_{a}"] == 0.0), a
    peak = np.abs(inj).max()
    assert abs(peak / case["excitation"]["amplitude_a"] - 1) < 0.01, peak
    # Exactly the FMU's signal on libcosim's clock ...
    lone = lone_injected("fmi2", {n: v for n, (_, v) in ssv.items()}, STEPS, "ns", sensitivity["dir"])
    assert np.array_equal(inj.view(np.uint64), lone.view(np.uint64))
    # ... and cosim's record to 1e-12 of the peak (the clocks differ by about one ulp of t).
    k, ref = cosim_signal(sensitivity, "controller::injected_z1")
    d_inj = rel(inj[k], ref)
    worst = {}
    for s in SIGNALS:
        if s.startswith("controller::injected") and s != "controller::injected_z1":
            continue
        kk, r = cosim_signal(sensitivity, s)
        worst[s] = rel(got[s][kk], r)
    print(f"libcosim vs cosim (Jacobi), {STEPS} steps: injected_z1 {d_inj:.3e} of its peak; "
          + ", ".join(f"{s.split('::')[1]} {v:.2e}" for s, v in worst.items()))
    assert d_inj < 1e-12, d_inj
    # The total current and the loop: to rounding, as the other SSP tests (1e-9 of each signal's range).
    assert max(worst.values()) < 1e-9, worst


def test_ecos_runs_the_shipped_sensitivity_ssp_as_cosim(sensitivity):
    _, _, case = shipped_case()
    got, ints, reals, t_end = master("ecos", sensitivity["ssp"], sensitivity["dir"] / "ecos.npz")
    assert abs(t_end - STEPS * H) < 1e-9
    ssv = read_ssv(sensitivity["ssp"], "controller")
    assert ints == {n: ssv[n][1] for n in CTRL_INTS}, ints
    assert reals == {n: ssv[n][1] for n in CTRL_REALS}, reals
    inj = got["controller::injected_z1"]
    for a in ("y1", "y4", "z4"):
        assert np.all(got[f"controller::injected_{a}"] == 0.0), a
    assert abs(np.abs(inj).max() / case["excitation"]["amplitude_a"] - 1) < 0.01
    # Exactly the FMU's signal on ecos's accumulated clock.
    lone = lone_injected("fmi2", {n: v for n, (_, v) in ssv.items()}, STEPS, "sum", sensitivity["dir"])
    assert np.array_equal(inj.view(np.uint64), lone.view(np.uint64))
    # Against cosim: ecos's clock drifts from k h (printed), so the
    # signal differs by its slope times the drift, far above 1e-12.
    t, _ = clock("sum", STEPS + 1)
    drift = max(abs(tk - k * H) for k, tk in enumerate(t))
    k, ref = cosim_signal(sensitivity, "controller::injected_z1")
    d_inj = rel(inj[k], ref)
    slope = np.abs(np.diff(ref)).max() / (4 * H)
    bound = 2 * slope * drift / np.abs(ref).max()
    worst = {}
    for s in SIGNALS:
        if s.startswith("controller::injected") and s != "controller::injected_z1":
            continue
        kk, r = cosim_signal(sensitivity, s)
        worst[s] = rel(got[s][kk], r)
    print(f"ecos vs cosim (Jacobi), {STEPS} steps: clock drift {drift:.2e} s, injected_z1 {d_inj:.3e} of its peak "
          f"(drift bound {bound:.2e}); " + ", ".join(f"{s.split('::')[1]} {v:.2e}" for s, v in worst.items()))
    assert d_inj < bound, (d_inj, bound)
    assert max(worst.values()) < 1e-9, worst


@pytest.mark.xfail(strict=True, reason=(
    "ecos (ecospy 0.7.2) with FMI 3 sets a parameter set's Int32 and UInt64 values in one fmi3SetInt32 call "
    "(typed by its first value reference); the FMU refuses the call ('value reference 18 (`excitation_seed`) "
    "is not of type Int32', ecos logs it at debug level only) and ecos goes on: no integer parameter applied, "
    "the generator stays off"))
def test_ecos_applies_the_integer_excitation_parameters_with_fmi3(sensitivity):
    text, _, _ = shipped_case()
    d = sensitivity["dir"]
    fmi3 = re.sub(r"(?m)^fmi_version = 2$", "fmi_version = 3", text)
    (d / "fmi3.toml").write_text(fmi3)
    ssp = d / "fmi3.ssp"
    cosim("ssp", "--out", ssp, "--campaign", d / "fmi3.toml", "--scenario", CASE)
    ssv = read_ssv(ssp, "controller")
    assert ssv["excitation_kind"] == ("Integer", 1) and ssv["excitation_seed"] == ("Integer", 13)
    n = 2000
    got, _, reals, _ = master("ecos", ssp, d / "ecos3.npz", steps=n)
    assert reals == {k: ssv[k][1] for k in CTRL_REALS}  # the Float64 parameters do arrive
    inj = got["controller::injected_z1"]
    lone = lone_injected("fmi3", {k: v for k, (_, v) in ssv.items()}, n, "sum", d)
    assert np.abs(inj).max() > 0.0, "ecos FMI 3: injected_z1 = 0, the Int32/UInt64 excitation parameters were not applied"
    assert np.array_equal(inj.view(np.uint64), lone.view(np.uint64))


if __name__ == "__main__":
    main()
