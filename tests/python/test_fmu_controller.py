"""AmbController FMU (FMI 2.0 and 3.0) checked from the outside.

Needs the archives under target/fmu, built by `cargo xtask fmu`, and a Python
with fmpy, numpy, scipy, pytest and fmu-manipulation-toolbox (`fmutool`).

The reference is the transfer function of Eq. (4) times ks, discretized by
scipy.signal.cont2discrete (zero-order hold) per communication step size. The
companion realization of that transfer function is badly scaled (a0 is of
order 1e23 1/s^6), so the reference first balances it with
scipy.linalg.matrix_balance (a diagonal power-of-two similarity, exact in
floating point): the same transfer function, a well-conditioned matrix
exponential. `test_unbalanced_reference_is_the_same_system` shows that the
unbalanced realization agrees to its own, poorer, accuracy.
"""

import ctypes
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.signal as sig
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2StepFinishedTYPE
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "fmu"
AXES = ["y1", "y4", "z1", "z4"]
VERSIONS = ["fmi2", "fmi3"]


def fmu_path(version):
    path = FMU_DIR / version / "AmbController.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo xtask fmu` first")
    return str(path)


@pytest.fixture(scope="module", params=VERSIONS)
def version(request):
    return request.param


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    dirs = {v: extract(fmu_path(v), str(tmp_path_factory.mktemp(v))) for v in VERSIONS}
    yield dirs
    for d in dirs.values():
        shutil.rmtree(d, ignore_errors=True)


class Controller:
    """One instance driven through fmpy's low-level FMI 2 or FMI 3 API."""

    def __init__(self, version, unzip_dir, logger=None, logging_on=False, name="ctrl"):
        self.version = version
        self.md = read_model_description(fmu_path(version))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        token = self.md.guid if version == "fmi2" else self.md.instantiationToken
        if version == "fmi2":
            self.fmu = FMU2Slave(guid=token, unzipDirectory=unzip_dir, modelIdentifier="AmbController", instanceName=name)
            callbacks = None
            if logger is not None:
                callbacks = fmi2CallbackFunctions()
                callbacks.logger = fmi2CallbackLoggerTYPE(
                    lambda env, inst, status, cat, msg: logger(status, cat.decode(), msg.decode())
                )
                callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, s: None)
                callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: None)
                callbacks.stepFinished = fmi2StepFinishedTYPE()
                callbacks.componentEnvironment = None
            self.fmu.instantiate(callbacks=callbacks, loggingOn=logging_on)
        else:
            self.fmu = FMU3Slave(guid=token, unzipDirectory=unzip_dir, modelIdentifier="AmbController", instanceName=name)
            cb = None
            if logger is not None:
                cb = lambda env, status, cat, msg: logger(status, cat.decode(), msg.decode())  # noqa: E731
            self.fmu.instantiate(loggingOn=logging_on, logMessage=cb)

    def init(self, params=None):
        if self.version == "fmi2":
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        for name, value in (params or {}).items():
            self.set([name], [value])
        self.fmu.exitInitializationMode()

    def set(self, names, values):
        vrs = [self.vr[n] for n in names]
        if self.version == "fmi2":
            self.fmu.setReal(vrs, list(values))
        else:
            self.fmu.setFloat64(vrs, list(values))

    def get(self, names):
        vrs = [self.vr[n] for n in names]
        if self.version == "fmi2":
            return np.array(self.fmu.getReal(vrs))
        return np.array(self.fmu.getFloat64(vrs))

    def step(self, t, h):
        self.fmu.doStep(t, h)

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def start_values(version):
    md = read_model_description(fmu_path(version))
    return {v.name: float(v.start) for v in md.modelVariables if v.start is not None}


def canonical(start):
    """A, B, C of one axis, Eq. (5)-(8): x1' = -a5 x1 - ... - a0 x6 + ks y, u = c5 x1 + ... + c0 x6."""
    a = [start[f"a{k}"] for k in range(6)]
    c = [start[f"c{k}"] for k in range(6)]
    A = np.zeros((6, 6))
    A[0, :] = [-a[5 - j] for j in range(6)]
    A[1:, :-1] = np.eye(5)
    B = np.zeros((6, 1))
    B[0, 0] = start["sensor_gain_v_m"]
    C = np.array([[c[5 - j] for j in range(6)]])
    return A, B, C


def reference(A, B, C, kp, steps, u, balance=True):
    """States after each step and the current kp C x from them (ZOH input)."""
    T = np.eye(6)
    if balance:
        A, T = sla.matrix_balance(A, permute=False)
        B = np.linalg.solve(T, B)
        C = C @ T
    cache = {}
    z = np.zeros(6)
    xs, currents = [], []
    for h, uk in zip(steps, u):
        if h not in cache:
            Ad, Bd, _, _, _ = sig.cont2discrete((A, B, C, np.zeros((1, 1))), h, method="zoh")
            cache[h] = (Ad, Bd[:, 0])
        Ad, Bd = cache[h]
        z = Ad @ z + Bd * uk
        xs.append(T @ z)
        currents.append(kp * (C @ z)[0])
    return np.array(xs), np.array(currents)


def signals(n_steps):
    """Variable communication steps and four different input signals [m]."""
    rng = np.random.default_rng(7)
    steps = np.array([1e-4] * 300 + [2.5e-5] * 200 + [7e-4] * 40 + [3.3e-4] * 60 + [1e-5] * 100)[:n_steps]
    t = np.concatenate([[0.0], np.cumsum(steps)[:-1]])
    u = np.stack(
        [
            1e-5 * np.sin(2 * np.pi * 80 * t),
            -2e-5 * np.sin(2 * np.pi * 300 * t + 0.3),
            3e-6 * rng.standard_normal(len(t)),
            2e-6 * np.sign(np.sin(2 * np.pi * 40 * t)),
        ],
        axis=1,
    )
    return t, steps, u


# ---------------------------------------------------------------- structure


@pytest.mark.parametrize("v", VERSIONS)
def test_fmpy_validation_reports_no_problem(v):
    problems = validate_fmu(fmu_path(v))
    assert problems == [], problems


@pytest.mark.parametrize("v", VERSIONS)
def test_fmutool_check_reports_no_error(v):
    exe = shutil.which("fmutool", path=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    if exe is None:
        pytest.fail("fmutool not found: pip install fmu-manipulation-toolbox==2.0")
    out = subprocess.run([exe, "-input", fmu_path(v), "-check"], capture_output=True, text=True)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    assert "ERROR" not in text.upper().replace("NO SEMANTIC ERROR", ""), text
    assert f"compliant with FMI-{v[-1]}.0" in text, text


@pytest.mark.parametrize("v", VERSIONS)
def test_model_description_declares_the_interface(v):
    md = read_model_description(fmu_path(v))
    names = {x.name: x for x in md.modelVariables}
    for axis in AXES:
        assert names[f"bearing_{axis}"].causality == "input" and names[f"bearing_{axis}"].unit == "m"
        assert names[f"current_{axis}"].causality == "output" and names[f"current_{axis}"].unit == "A"
        for k in range(1, 7):
            x = names[f"x_{axis}_{k}"]
            assert x.causality == "output" and x.unit == "V"
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    assert md.coSimulation.canGetAndSetFMUstate
    assert md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.needsExecutionTool
    # No direct feedthrough from the displacements: only the test-current
    # inputs reach outputs, each its own axis' current and injected current.
    for o in md.outputs:
        axis = o.variable.name.split("_")[-1]
        if o.variable.name.startswith(("current_", "injected_")):
            assert [d.name for d in o.dependencies] == [f"excitation_{axis}"], o.variable.name
        else:
            assert len(o.dependencies) == 0, o.variable.name


# ---------------------------------------------------------------- numerics


def test_matches_the_scipy_reference(version, unzipped):
    start = start_values(version)
    A, B, C = canonical(start)
    kp = start["amplifier_gain_a_v"]
    t, steps, u = signals(700)
    ctrl = Controller(version, unzipped[version])
    ctrl.init()
    inputs = [f"bearing_{a}" for a in AXES]
    outputs = [f"current_{a}" for a in AXES] + [f"x_{a}_{k}" for a in AXES for k in range(1, 7)]
    got = []
    for tk, h, uk in zip(t, steps, u):
        ctrl.set(inputs, uk)
        ctrl.step(tk, h)
        got.append(ctrl.get(outputs))
    ctrl.free()
    got = np.array(got)
    for i, axis in enumerate(AXES):
        xs, currents = reference(A, B, C, kp, steps, u[:, i])
        scale = np.max(np.abs(currents))
        err = np.max(np.abs(got[:, i] - currents)) / scale
        assert err < 1e-12, f"{version} current_{axis}: relative error {err:.3e}"
        # The FMU's states are in normalised time tau = w0 t: x_k = w0^k x_k(physical).
        w0 = abs(start["a0"]) ** (1.0 / 6.0)
        states = got[:, 4 + 6 * i : 10 + 6 * i] / w0 ** np.arange(1, 7)
        xerr = np.max(np.abs(states - xs), axis=0) / np.max(np.abs(xs), axis=0)
        assert np.all(xerr < 1e-12), f"{version} states of {axis}: relative errors {xerr}"


def test_unbalanced_reference_is_the_same_system(version, unzipped):
    start = start_values(version)
    A, B, C = canonical(start)
    kp = start["amplifier_gain_a_v"]
    t, steps, u = signals(300)
    _, balanced = reference(A, B, C, kp, steps, u[:, 0])
    _, raw = reference(A, B, C, kp, steps, u[:, 0], balance=False)
    assert np.max(np.abs(raw - balanced)) / np.max(np.abs(balanced)) < 1e-6


def test_simulate_fmu_settles_at_the_dc_gain(version):
    start = start_values(version)
    y = [1e-5, -2e-5, 3e-6, 0.0]
    result = simulate_fmu(
        fmu_path(version),
        stop_time=100.0,  # the default design has a leaky integrator (pole near -0.5 rad/s)
        output_interval=0.5,
        start_values={f"bearing_{a}": yi for a, yi in zip(AXES, y)},
        output=[f"current_{a}" for a in AXES],
    )
    g0 = start["c0"] / start["a0"]
    for a, yi in zip(AXES, y):
        want = start["amplifier_gain_a_v"] * g0 * start["sensor_gain_v_m"] * yi
        got = result[f"current_{a}"][-1]
        assert abs(got - want) <= 1e-9 * max(abs(want), 1e-15), (a, got, want)


# ---------------------------------------------------------------- FMU state


def test_state_save_restore_and_serialization_are_bit_identical(version, unzipped):
    t, steps, u = signals(200)
    inputs = [f"bearing_{a}" for a in AXES]
    outputs = [f"current_{a}" for a in AXES] + [f"x_y1_{k}" for k in range(1, 7)]

    def run(c, k0, k1):
        out = []
        for k in range(k0, k1):
            c.set(inputs, u[k])
            c.step(t[k], steps[k])
            out.append(c.get(outputs))
        return np.array(out)

    a = Controller(version, unzipped[version], name="a")
    a.init()
    run(a, 0, 120)
    if version == "fmi2":
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
    else:
        state = a.fmu.getFMUState()
        blob = a.fmu.serializeFMUState(state)
    first = run(a, 120, 200)
    if version == "fmi2":
        a.fmu.setFMUstate(state)
    else:
        a.fmu.setFMUState(state)
    second = run(a, 120, 200)
    assert np.array_equal(first.view(np.uint64), second.view(np.uint64))

    b = Controller(version, unzipped[version], name="b")
    b.init()
    if version == "fmi2":
        restored = b.fmu.deSerializeFMUstate(blob)
        b.fmu.setFMUstate(restored)
        b.fmu.freeFMUstate(restored)
        a.fmu.freeFMUstate(state)
    else:
        restored = b.fmu.deserializeFMUState(blob)
        b.fmu.setFMUState(restored)
        b.fmu.freeFMUState(restored)
        a.fmu.freeFMUState(state)
    third = run(b, 120, 200)
    assert np.array_equal(first.view(np.uint64), third.view(np.uint64))
    a.free()
    b.free()


# ---------------------------------------------------------------- errors and logging


def test_wrong_calls_fail_and_are_logged(version, unzipped):
    messages = []
    ctrl = Controller(version, unzipped[version], logger=lambda s, c, m: messages.append((s, c, m)))
    with pytest.raises(Exception):
        ctrl.step(0.0, 1e-3)  # before initialization
    ctrl.init()
    with pytest.raises(Exception):
        ctrl.set(["sensor_gain_v_m"], [1.0])  # fixed parameter after initialization
    with pytest.raises(Exception):
        ctrl.step(1.0, 1e-3)  # wrong communication point
    ctrl.step(0.0, 1e-3)  # still usable
    ctrl.free()
    errors = [m for s, c, m in messages if c == "logStatusError"]
    assert any("not allowed in state" in m for m in errors), messages
    assert any("fixed parameter" in m for m in errors), messages
    assert any("currentCommunicationPoint" in m for m in errors), messages


def test_invalid_parameter_is_named(version, unzipped):
    messages = []
    ctrl = Controller(version, unzipped[version], logger=lambda s, c, m: messages.append((s, c, m)))
    with pytest.raises(Exception):
        ctrl.init({"sensor_gain_v_m": 0.0})
    assert any("sensor_gain_v_m" in m for _, _, m in messages), messages
    ctrl.fmu.freeInstance()


def test_debug_logging_reports_events(version, unzipped):
    messages = []
    ctrl = Controller(version, unzipped[version], logger=lambda s, c, m: messages.append((s, c, m)), logging_on=True)
    ctrl.init()
    ctrl.free()
    assert any(c == "logEvents" and "controller ready" in m for _, c, m in messages), messages


def test_two_instances_in_one_process_are_independent(version, unzipped):
    a = Controller(version, unzipped[version], name="a")
    b = Controller(version, unzipped[version], name="b")
    a.init()
    b.init()
    a.set(["bearing_y1"], [1e-5])
    a.step(0.0, 1e-3)
    b.step(0.0, 1e-3)
    assert a.get(["current_y1"])[0] != 0.0
    assert b.get(["current_y1"])[0] == 0.0
    a.free()
    b.free()


# ---------------------------------------------------------------- test-signal generator (excitation)
#
# The generator checked from the outside: numpy's FFT of what the FMU reports
# (lines on harmonics of 1/period in the band only, the peak), the injected
# current on one axis and nowhere else, the FMU state, the limit check and the
# direct feedthrough of the `excitation_<axis>` inputs.

H_EXC = 1e-4
# Multisine on z1, 0.05 A, 10-800 Hz, period 0.1 s (1000 steps), at most 40 lines.
MULTISINE_Z1 = {
    "excitation_kind": 1,
    "excitation_axis": 2,
    "excitation_amplitude_a": 0.05,
    "excitation_f_min_hz": 10.0,
    "excitation_f_max_hz": 800.0,
    "excitation_period_s": 0.1,
    "excitation_lines": 40,
    "excitation_seed": 3,
}
INJECTED = [f"injected_{a}" for a in AXES]
CURRENTS = [f"current_{a}" for a in AXES]
STATES = [f"x_{a}_{k}" for a in AXES for k in range(1, 7)]


def set_typed(ctrl, params):
    """Sets parameters of any type: Integer (FMI 2), Int32 / UInt64 (FMI 3) or Real / Float64."""
    types = {v.name: v.type for v in ctrl.md.modelVariables}
    for name, value in params.items():
        vr = [ctrl.vr[name]]
        ty = types[name]
        if ty in ("Real", "Float64"):
            ctrl.set([name], [float(value)])
        elif ty in ("Integer", "Int32"):
            (ctrl.fmu.setInteger if ctrl.version == "fmi2" else ctrl.fmu.setInt32)(vr, [int(value)])
        elif ty == "UInt64":
            ctrl.fmu.setUInt64(vr, [int(value)])
        else:
            raise AssertionError(f"{name}: unexpected type {ty}")


def get_int(ctrl, name):
    vr = [ctrl.vr[name]]
    if ctrl.version == "fmi2":
        return ctrl.fmu.getInteger(vr)[0]
    ty = {v.name: v.type for v in ctrl.md.modelVariables}[name]
    return (ctrl.fmu.getUInt64 if ty == "UInt64" else ctrl.fmu.getInt32)(vr)[0]


def init_typed(ctrl, params=None):
    """Controller.init with parameters of any type."""
    if ctrl.version == "fmi2":
        ctrl.fmu.setupExperiment(startTime=0.0)
        ctrl.fmu.enterInitializationMode()
    else:
        ctrl.fmu.enterInitializationMode(startTime=0.0)
    set_typed(ctrl, params or {})
    ctrl.fmu.exitInitializationMode()


def displacements(n, h=H_EXC):
    """Four different bearing displacement signals [m] at t_k = k h."""
    t = np.arange(n) * h
    return np.stack([1e-5 * np.sin(2 * np.pi * 80 * t), -2e-5 * np.sin(2 * np.pi * 300 * t + 0.3),
                     3e-6 * np.sin(2 * np.pi * 17 * t), 2e-6 * np.sign(np.sin(2 * np.pi * 40 * t))], axis=1)


def drive(ctrl, k0, k1, u=None, names=CURRENTS + INJECTED + STATES, h=H_EXC):
    """Steps k0..k1-1 at t_k = k h (displacements u[k], else zero); the outputs after each step."""
    inputs = [f"bearing_{a}" for a in AXES]
    out = []
    for k in range(k0, k1):
        if u is not None:
            ctrl.set(inputs, u[k])
        ctrl.step(k * h, h)
        out.append(ctrl.get(names))
    return np.array(out)


def test_generator_puts_the_multisine_on_its_lines_on_z1_only(version, unzipped):
    period = MULTISINE_Z1["excitation_period_s"]
    n = round(period / H_EXC)
    on = Controller(version, unzipped[version], name="on")
    init_typed(on, MULTISINE_Z1)
    assert get_int(on, "excitation_seed") == 3 and get_int(on, "excitation_axis") == 2
    off = Controller(version, unzipped[version], name="off")
    off.init()
    # Two periods from t = 0, zero displacements; the second period is analysed.
    a = drive(on, 0, 2 * n)
    b = drive(off, 0, 2 * n)
    cur, inj, states = a[:, :4], a[:, 4:8], a[:, 8:]
    # Only z1 is excited; the test current does not reach the controller states.
    for i, axis in enumerate(AXES):
        if axis != "z1":
            assert np.all(inj[:, i] == 0.0) and np.all(cur[:, i] == 0.0), axis
    assert np.all(states == 0.0)
    # current - injected is the current without the generator, bit for bit.
    diff = cur[:, 2] - inj[:, 2]
    assert np.array_equal(diff.view(np.uint64), b[:, 2].view(np.uint64))
    # The signal is periodic with the period (samples at t = (k+1) h).
    x = inj[n:, 2]
    assert np.max(np.abs(inj[:n, 2] - x)) <= 1e-12 * 0.05
    X = np.abs(np.fft.rfft(x)) / n  # bin j is j / period = 10 j Hz
    band = np.arange(1, 81)  # harmonics of 10 Hz in [10, 800] Hz
    strong = np.flatnonzero(X > 1e-6 * X.max())
    weakest = X[strong].min()
    off_line = np.setdiff1d(np.arange(len(X)), strong)
    worst = X[off_line].max(initial=0.0)
    print(f"{version}: {len(strong)} lines {strong[0] * 10}-{strong[-1] * 10} Hz, weakest {weakest:.3e} A, "
          f"largest off-line bin {worst:.3e} A ({worst / weakest:.2e} of the weakest), peak {np.abs(x).max():.6f} A")
    assert set(strong) <= set(band), strong
    assert strong[0] == 1 and strong[-1] == 80, strong  # the band edges are lines
    assert 10 <= len(strong) <= 40
    assert worst < 1e-9 * weakest
    # Equal amplitude on every line (a flat multisine).
    assert X[strong].max() / weakest < 1 + 1e-9
    peak = np.abs(x).max()
    assert abs(peak / 0.05 - 1) < 0.01, peak
    on.free()
    off.free()


def test_generator_adds_to_the_control_current_without_touching_the_loop(version, unzipped):
    # With displacements in: the states are those of the instance without the
    # generator, and current = (current without it) + injected, one rounding.
    n = 600
    u = displacements(n)
    on = Controller(version, unzipped[version], name="on")
    init_typed(on, MULTISINE_Z1)
    off = Controller(version, unzipped[version], name="off")
    off.init()
    a, b = drive(on, 0, n, u), drive(off, 0, n, u)
    assert np.array_equal(a[:, 8:].view(np.uint64), b[:, 8:].view(np.uint64))
    assert np.all(b[:, 4:8] == 0.0)
    assert np.any(b[:, 2] != 0.0) and np.any(a[:, 6] != 0.0)
    want = b[:, :4] + a[:, 4:8]
    assert np.array_equal(a[:, :4].view(np.uint64), want.view(np.uint64))
    on.free()
    off.free()


def test_state_with_the_generator_on_is_restored_bit_for_bit(version, unzipped):
    n0, n1 = 730, 1500  # saved mid-period (the period is 1000 steps)
    u = displacements(n1)
    a = Controller(version, unzipped[version], name="a")
    init_typed(a, MULTISINE_Z1)
    drive(a, 0, n0, u)
    at_save = a.get(CURRENTS + INJECTED)
    assert at_save[6] != 0.0
    if version == "fmi2":
        state = a.fmu.getFMUstate()
        blob = a.fmu.serializeFMUstate(state)
    else:
        state = a.fmu.getFMUState()
        blob = a.fmu.serializeFMUState(state)
    first = drive(a, n0, n1, u)
    if version == "fmi2":
        a.fmu.setFMUstate(state)
    else:
        a.fmu.setFMUState(state)
    assert np.array_equal(a.get(CURRENTS + INJECTED).view(np.uint64), at_save.view(np.uint64))
    second = drive(a, n0, n1, u)
    assert np.array_equal(first.view(np.uint64), second.view(np.uint64))

    # Restored into an instance initialised with the generator off: the
    # generator's settings and clock come with the state.
    b = Controller(version, unzipped[version], name="b")
    b.init()
    if version == "fmi2":
        restored = b.fmu.deSerializeFMUstate(bytes(blob))
        b.fmu.setFMUstate(restored)
        b.fmu.freeFMUstate(restored)
        a.fmu.freeFMUstate(state)
    else:
        restored = b.fmu.deserializeFMUState(bytes(blob))
        b.fmu.setFMUState(restored)
        b.fmu.freeFMUState(restored)
        a.fmu.freeFMUState(state)
    assert get_int(b, "excitation_kind") == 1 and get_int(b, "excitation_seed") == 3
    assert np.array_equal(b.get(CURRENTS + INJECTED).view(np.uint64), at_save.view(np.uint64))
    third = drive(b, n0, n1, u)
    assert np.array_equal(first.view(np.uint64), third.view(np.uint64))
    assert np.any(third[:, 6] != 0.0)
    a.free()
    b.free()


def test_amplitude_above_the_current_limit_is_refused_and_named(version, unzipped):
    messages = []
    ctrl = Controller(version, unzipped[version], logger=lambda s, c, m: messages.append((s, c, m)))
    with pytest.raises(Exception):
        init_typed(ctrl, dict(MULTISINE_Z1, excitation_amplitude_a=0.4))
    ctrl.fmu.freeInstance()
    errors = [m for s, c, m in messages if c == "logStatusError"]
    print(f"{version}: {errors}")
    assert any("excitation_amplitude_a" in m and "current_limit_a" in m for m in errors), messages
    assert any("0.4" in m and "0.307" in m for m in errors), messages
    # Below the default limit (0.307 A), and 0.4 A under a raised limit, are accepted.
    for params in (dict(MULTISINE_Z1, excitation_amplitude_a=0.3),
                   dict(MULTISINE_Z1, excitation_amplitude_a=0.4, current_limit_a=0.5)):
        ok = Controller(version, unzipped[version], name="ok")
        init_typed(ok, params)
        peak = np.abs(drive(ok, 0, 1000, names=["injected_z1"])).max()
        assert abs(peak / params["excitation_amplitude_a"] - 1) < 0.01
        ok.free()


def test_excitation_inputs_pass_straight_to_the_currents(version, unzipped):
    md = read_model_description(fmu_path(version))
    deps = {o.variable.name: sorted(d.name for d in o.dependencies) for o in md.outputs}
    for axis in AXES:
        assert deps[f"current_{axis}"] == [f"excitation_{axis}"]
        assert deps[f"injected_{axis}"] == [f"excitation_{axis}"]
    assert all(deps[s] == [] for s in STATES)

    u = displacements(301)
    ctrl = Controller(version, unzipped[version])
    ctrl.init()
    # Right after initialization (zero state) and mid-run, with no doStep in between.
    for k0, k1 in ((0, 0), (0, 300)):
        drive(ctrl, k0, k1, u)
        for i, axis in enumerate(AXES):
            before = ctrl.get(CURRENTS + INJECTED)
            v = 0.01 * (i + 1) + 1e-3 / 3
            ctrl.set([f"excitation_{axis}"], [v])
            after = ctrl.get(CURRENTS + INJECTED)
            assert after[4 + i] == v
            assert after[i] == before[i] + v, (axis, after[i], before[i] + v)
            others = [j for j in range(4) if j != i]
            assert np.array_equal(after[others], before[others])
            assert np.array_equal(after[[4 + j for j in others]], before[[4 + j for j in others]])
            ctrl.set([f"excitation_{axis}"], [0.0])
            assert np.array_equal(ctrl.get(CURRENTS + INJECTED), before)
    # Held over a step like any input, and kept out of the controller states:
    # the next step's states are those of an instance without it.
    ref = Controller(version, unzipped[version], name="ref")
    ref.init()
    drive(ref, 0, 300, u)
    ctrl.set(["excitation_y4"], [0.02])
    a, b = drive(ctrl, 300, 301, u), drive(ref, 300, 301, u)
    ctrl.free()
    ref.free()
    assert np.array_equal(a[0, 8:], b[0, 8:]) and np.any(b[0, 8:] != 0.0)
    assert a[0, 5] == 0.02 and a[0, 1] == b[0, 1] + 0.02

    # With the generator on the same axis, the input adds to it.
    gen = Controller(version, unzipped[version], name="gen")
    init_typed(gen, MULTISINE_Z1)
    drive(gen, 0, 123)
    g = gen.get(["injected_z1"])[0]
    assert g != 0.0
    gen.set(["excitation_z1"], [0.001])
    assert gen.get(["injected_z1"])[0] == 0.001 + g
    gen.free()
