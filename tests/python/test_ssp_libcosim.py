"""libcosim (libcosimpy) runs the SSP archive `cosim ssp` writes and gives
cosim's trajectories.

The scenario has a fault (segment 2, position 1), unbalance, sensor noise
and seed 7, so the plant's parameter set (`resources/<name>-plant.ssv`)
decides the trajectory. libcosimpy 0.0.6 cannot name a parameter set
(`cosim_ssp_execution_create` has no such argument); libcosim applies a
component's first one, and `cosim ssp` writes one per component.

libcosim steps Jacobi-wise (masters.py), so cosim runs the scenario with
`ordering = "jacobi"`. Its clock is integer nanoseconds and the FMU gets
h = t_{k+1} - t_k in double, which differs from cosim's h in the last bits
now and then; the noise factor is continuous in h
(test_masters_agree.py::test_noise_realization_is_continuous_in_the_step_size),
so the two agree to rounding, not bit for bit: rtol 1e-9 of each signal's
range, as for ecospy in test_cosim_masters.py.
"""

import json
import re
import subprocess
import sys
import zipfile

import numpy as np

import _cosim

H, STEPS = 1e-4, 1000
NAME = "libcosim-fault"
SEED = 7
PLANT = {"fault_segment": 2, "fault_position": 1, "sensor_noise_m2_s": 1e-14, "d1_mass_eccentricity_kg_m": 2e-7}
BEARINGS = [f"bearing_{a}" for a in _cosim.AXES]
MASTERS_PY = str(_cosim.ROOT / "tests" / "python" / "masters.py")


def campaign(path):
    """Two scenarios, so `--scenario` has to pick the right one: the decoy
    (all defaults, seed 1) would give another trajectory."""
    lines = ["[defaults]", "fmi_version = 2",
             f"plant_fmu = {json.dumps(str(_cosim.fmu(2, 'RotorAmb')))}",
             f"controller_fmu = {json.dumps(str(_cosim.fmu(2, 'AmbController')))}",
             f"duration_s = {STEPS * H!r}", f"step_s = {H!r}", 'ordering = "jacobi"', 'format = "csv"',
             f"record = {json.dumps(BEARINGS)}",
             "[[scenario]]", 'name = "decoy"',
             "[[scenario]]", f'name = "{NAME}"', f"seed = {SEED}", "[scenario.plant]"]
    lines += [f"{k} = {json.dumps(v)}" for k, v in PLANT.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def libcosim(ssp, out, read_back):
    """masters.py in a subprocess (libcosim's native library must not take pytest down)."""
    cmd = [sys.executable, MASTERS_PY, "libcosim", "--fmi", "2", "--steps", str(STEPS), "--h", repr(H),
           "--ssp", str(ssp), "--plant-params", json.dumps(read_back), "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"libcosim exited with {r.returncode}:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


def without_parameter_bindings(src, dst):
    """The same archive with the components' ParameterBindings and the .ssv files removed."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            if item.filename.endswith(".ssv"):
                continue
            data = zin.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                ssd = data.decode()
                stripped = re.sub(r"\s*<ssd:ParameterBindings>.*?</ssd:ParameterBindings>", "", ssd, flags=re.S)
                assert stripped != ssd and "ParameterBinding" not in stripped
                data = stripped.encode()
            zout.writestr(item, data)
    return dst


def test_libcosim_runs_the_ssp_cosim_writes_and_agrees(tmp_path):
    f = campaign(tmp_path / "campaign.toml")
    ssp = tmp_path / f"{NAME}.ssp"
    _cosim.run("ssp", "--out", ssp, "--campaign", f, "--scenario", NAME)
    with zipfile.ZipFile(ssp) as z:
        assert f"resources/{NAME}-plant.ssv" in z.namelist()
        ssv = z.read(f"resources/{NAME}-plant.ssv").decode()
    assert f'name="noise_seed"><ssv:Integer value="{SEED}"/>' in ssv

    _cosim.run("run", f, "--out", tmp_path / "out", "--only", NAME)
    names, data = _cosim.read_csv(tmp_path / "out" / f"{NAME}.csv")
    assert names == BEARINGS and data.shape == (STEPS + 1, 1 + len(BEARINGS))
    ref = data[1:, 1:]  # cosim's row 0 is t = 0; libcosim records after each step

    expected = dict(PLANT, noise_seed=SEED)
    got = libcosim(ssp, tmp_path / "libcosim.npz", expected)
    assert abs(got["t"][0] - STEPS * H) < 1e-12
    for name, value in expected.items():
        assert got[f"param:{name}"][0] == value, f"libcosim read plant.{name} = {got[f'param:{name}'][0]}, the SSV says {value}"
    lc = np.column_stack([got[s] for s in BEARINGS])
    scale = np.abs(ref).max(axis=0)
    assert (scale > 0).all()
    err = float((np.abs(lc - ref) / scale).max())
    print(f"libcosim vs cosim run (Jacobi), {STEPS} steps, bearing sensors: max rel diff {err:.3e}")
    assert err < 1e-9, err

    # The parameter set is what makes it agree: without it libcosim runs the FMU defaults.
    bare = without_parameter_bindings(ssp, tmp_path / "bare.ssp")
    plain = libcosim(bare, tmp_path / "bare.npz", {"noise_seed": SEED, "fault_segment": PLANT["fault_segment"]})
    assert plain["param:noise_seed"][0] != SEED and plain["param:fault_segment"][0] != PLANT["fault_segment"]
    lc0 = np.column_stack([plain[s] for s in BEARINGS])
    d = float((np.abs(lc0 - ref) / scale).max())
    print(f"libcosim without the parameter set vs cosim run: max rel diff {d:.3e}")
    assert d > 1e-3, d
