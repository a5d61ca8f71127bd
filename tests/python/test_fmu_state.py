"""FMU state, threads and memory of both FMUs (FMI 2 and FMI 3), through fmpy.

- get state, run, set state, run again: bit-identical, in the closed loop
  (both FMUs' states, plant noise generator included);
- the same through serialize / deserialize into fresh instances whose
  parameters differ (the state carries them);
- 8 loops in 8 threads (each its own pair of instances of the same loaded
  libraries) equal 8 sequential runs bit for bit;
- 1000 instantiate / initialize / step / free cycles per FMU and version do
  not grow the resident set (VmRSS of /proc/self/status, in a subprocess);
- loading and unloading the library (fmpy frees it with every instance, as
  `simulate_fmu` does per run) does not grow it either;
- valgrind --leak-check=full on a small C driver (tests/c/fmu_cycles.c):
  no definite leak and no memory error, including after dlclose.
"""

import os
import shutil
import subprocess
import sys
import threading

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

import fmpy_master as M

VERSIONS = ["fmi2", "fmi3"]
H = 1e-4


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    d = tmp_path_factory.mktemp("unzipped")
    return {(v, n): extract(str(M.fmu_path(v, n)), str(d / f"{v}_{n}")) for v in VERSIONS for n in ("RotorAmb", "AmbController")}


def make_loop(version, unzipped, plant_params=None, tag=""):
    plant = M.Slave(version, "RotorAmb", unzipped[(version, "RotorAmb")], f"plant{tag}", plant_params)
    ctrl = M.Slave(version, "AmbController", unzipped[(version, "AmbController")], f"ctrl{tag}")
    return plant, ctrl


def run(plant, ctrl, k0, k1):
    """Gauss-Seidel steps k0..k1-1; returns sensors, disc d2 signals and currents, bits."""
    rows = []
    for k in range(k0, k1):
        t = k * H
        plant.set(M.CURRENTS, ctrl.get(M.CURRENTS))
        plant.step(t, H)
        y = plant.get(M.SENSORS)
        ctrl.set(M.SENSORS, y)
        ctrl.step(t, H)
        rows.append(y + plant.get(["d2_y", "d2_vz"]) + ctrl.get(M.CURRENTS + ["x_z4_6"]))
    return np.array(rows).view(np.uint64)


def get_state(s):
    return s.fmu.getFMUstate() if s.version == "fmi2" else s.fmu.getFMUState()


def set_state(s, st):
    (s.fmu.setFMUstate if s.version == "fmi2" else s.fmu.setFMUState)(st)


def free_state(s, st):
    (s.fmu.freeFMUstate if s.version == "fmi2" else s.fmu.freeFMUState)(st)


def serialize(s, st):
    return (s.fmu.serializeFMUstate if s.version == "fmi2" else s.fmu.serializeFMUState)(st)


def deserialize(s, blob):
    return (s.fmu.deSerializeFMUstate if s.version == "fmi2" else s.fmu.deserializeFMUState)(blob)


PARAMS = {"noise_seed": 9, "sensor_noise_m2_s": 1e-14}


@pytest.mark.parametrize("version", VERSIONS)
def test_state_restore_and_serialization_are_bit_identical(version, unzipped):
    plant, ctrl = make_loop(version, unzipped, PARAMS)
    run(plant, ctrl, 0, 300)
    states = [get_state(plant), get_state(ctrl)]
    blobs = [serialize(s, st) for s, st in zip((plant, ctrl), states)]
    first = run(plant, ctrl, 300, 500)
    for s, st in zip((plant, ctrl), states):
        set_state(s, st)
    second = run(plant, ctrl, 300, 500)
    assert np.array_equal(first, second), "set state and run again"
    # Once more from the same state object (it is not consumed by a set).
    for s, st in zip((plant, ctrl), states):
        set_state(s, st)
    assert np.array_equal(first, run(plant, ctrl, 300, 500))

    # Fresh instances with other parameters (default seed, no sensor noise):
    # the deserialized state carries the parameters, the noise generator and time.
    plant2, ctrl2 = make_loop(version, unzipped, None, tag="2")
    for s, blob in zip((plant2, ctrl2), blobs):
        st = deserialize(s, blob)
        set_state(s, st)
        free_state(s, st)
    third = run(plant2, ctrl2, 300, 500)
    assert np.array_equal(first, third), "deserialized into fresh instances"

    # The test can fail: without restoring, the continuation differs.
    fourth = run(plant, ctrl, 500, 700)
    assert not np.array_equal(first, fourth)
    for s, st in zip((plant, ctrl), states):
        free_state(s, st)
    for s in (plant, ctrl, plant2, ctrl2):
        s.free()


def test_serialized_state_is_refused_by_the_other_fmu_and_when_truncated(unzipped):
    plant, ctrl = make_loop("fmi2", unzipped)
    blob = serialize(plant, get_state(plant))
    with pytest.raises(Exception):
        deserialize(ctrl, blob)  # another model
    with pytest.raises(Exception):
        deserialize(plant, blob[:-1])  # truncated
    for s in (plant, ctrl):
        s.free()


# ---------------------------------------------------------------- threads


@pytest.mark.parametrize("version", VERSIONS)
def test_eight_threads_equal_eight_sequential_runs(version, unzipped):
    n_loops, n_steps = 8, 400
    params = [{"noise_seed": 100 + i, "sensor_noise_m2_s": 1e-14 * i} for i in range(n_loops)]
    sequential = []
    for i in range(n_loops):
        plant, ctrl = make_loop(version, unzipped, params[i], tag=str(i))
        sequential.append(run(plant, ctrl, 0, n_steps))
        plant.free()
        ctrl.free()

    results, errors = [None] * n_loops, []
    barrier = threading.Barrier(n_loops)

    def worker(i):
        try:
            plant, ctrl = make_loop(version, unzipped, params[i], tag=f"t{i}")
            barrier.wait()
            results[i] = run(plant, ctrl, 0, n_steps)
            plant.free()
            ctrl.free()
        except Exception as e:  # reported below
            errors.append((i, repr(e)))
            barrier.abort()

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(n_loops)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "a thread hung"
    assert not errors, errors
    for i in range(n_loops):
        assert np.array_equal(results[i], sequential[i]), f"loop {i} differs in a thread"
    assert len({r.tobytes() for r in sequential}) == n_loops  # the seeds make them differ


# ---------------------------------------------------------------- memory


def rss_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise RuntimeError("no VmRSS")


def cycles_worker(version, name, unzip_dir, n, mode):
    """Prints the VmRSS growth [kB] over n cycles after a warm-up of 50 + n."""
    md = read_model_description(str(M.fmu_path(version, name)))
    token = md.guid if version == "fmi2" else md.instantiationToken
    cls = FMU2Slave if version == "fmi2" else FMU3Slave

    def init_and_step(f):
        if version == "fmi2":
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
        else:
            f.enterInitializationMode(startTime=0.0)
        f.exitInitializationMode()
        f.doStep(0.0, H)
        f.doStep(H, H)
        st = f.getFMUstate() if version == "fmi2" else f.getFMUState()
        blob = f.serializeFMUstate(st) if version == "fmi2" else f.serializeFMUState(st)
        st2 = f.deSerializeFMUstate(blob) if version == "fmi2" else f.deserializeFMUState(blob)
        for s in (st, st2):
            (f.freeFMUstate if version == "fmi2" else f.freeFMUState)(s)
        f.terminate()

    if mode == "instances":  # the library stays loaded
        f = cls(guid=token, unzipDirectory=unzip_dir, modelIdentifier=name, instanceName="cycle")
        raw_free = f.fmi2FreeInstance if version == "fmi2" else f.fmi3FreeInstance

        def cycle():
            f.instantiate()
            init_and_step(f)
            raw_free(f.component)
    else:  # "library": fmpy's freeInstance also unloads the library

        def cycle():
            f = cls(guid=token, unzipDirectory=unzip_dir, modelIdentifier=name, instanceName="cycle")
            f.instantiate()
            init_and_step(f)
            f.freeInstance()

    # Growth over the second of two windows of n cycles: a leak grows in both,
    # while the allocator's one-time growth (arenas, caches; measured 0.5-1.3 MB
    # for fmpy's FMI 3 wrapper, the same after 1000 or 4000 cycles) is over by
    # then and only made this test flaky under load.
    for _ in range(50):
        cycle()
    for _ in range(n):
        cycle()
    before = rss_kb()
    for _ in range(n):
        cycle()
    print(rss_kb() - before)


def run_cycles(version, name, unzipped, n, mode):
    return subprocess.Popen(
        [sys.executable, __file__, "cycles", version, name, unzipped[(version, name)], str(n), mode],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )


@pytest.mark.parametrize("mode,n,limit_kb", [("instances", 1000, 1024), ("library", 200, 2500)])
def test_cycles_do_not_grow_memory(unzipped, mode, n, limit_kb):
    """RSS growth over n cycles below limit_kb (the tables alone leaked ~56 kB per library load)."""
    procs = {(v, name): run_cycles(v, name, unzipped, n, mode) for v in VERSIONS for name in ("RotorAmb", "AmbController")}
    growth = {}
    for key, p in procs.items():
        out, err = p.communicate(timeout=300)
        assert p.returncode == 0, f"{key}: {err[-2000:]}"
        growth[key] = int(out.split()[-1])
    print(f"VmRSS growth over {n} {mode} cycles [kB]: {growth}")
    assert all(g < limit_kb for g in growth.values()), growth


@pytest.mark.skipif(not (shutil.which("valgrind") and shutil.which("cc")), reason="needs valgrind and a C compiler")
def test_valgrind_finds_no_leak_or_error(unzipped, tmp_path):
    exe = tmp_path / "fmu_cycles"
    src = M.ROOT / "tests" / "c" / "fmu_cycles.c"
    cc = subprocess.run(["cc", "-O1", "-g", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(src), "-ldl"],
                        capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    procs = {}
    for v in VERSIONS:
        for name in ("RotorAmb", "AmbController"):
            md = read_model_description(str(M.fmu_path(v, name)))
            token = md.guid if v == "fmi2" else md.instantiationToken
            lib = os.path.join(unzipped[(v, name)], "binaries", "linux64" if v == "fmi2" else "x86_64-linux", f"{name}.so")
            procs[(v, name)] = subprocess.Popen(
                ["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite", "--error-exitcode=9",
                 str(exe), lib, v[-1], token, "2", "10", "unload"],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            )
    for key, p in procs.items():
        out, err = p.communicate(timeout=600)
        summary = [line for line in err.splitlines() if "ERROR SUMMARY" in line or "definitely lost" in line]
        print(key, summary)
        assert p.returncode == 0, f"{key}: exit {p.returncode}\n{err[-4000:]}"
        assert "definitely lost: 0 bytes" in err or "All heap blocks were freed" in err or "definitely lost" not in err, err[-4000:]


if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "cycles":
    cycles_worker(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6])
