#!/usr/bin/env python3
"""Closed-loop speed of three masters on the same FMUs (FMI 2 RotorAmb +
AmbController, h = 1e-4 s, Gauss-Seidel for cosim and fmpy, Jacobi for
ecos, which has no other ordering): simulated seconds per wall second.

    python3 bench/cosim_speed.py               # cosim 5 s, fmpy 0.5 s, ecos 5 s simulated
    python3 bench/cosim_speed.py --seconds 20  # longer runs (fmpy gets a tenth)
    python3 bench/cosim_speed.py --rounds 7    # more interleaved rounds (default 5)

Every master exchanges the 8 coupled signals each step and records the four
bearing displacements every 10th step: cosim to CSV, fmpy into a numpy
array, ecos through its CSV writer. "loop" rates exclude loading and
initialising the FMUs (cosim: the sidecar's loop_wall_time_s); cosim's
"end-to-end" includes unzip, dlopen, initialisation and writing. Needs
`cargo xtask fmu`; builds cosim in release if needed. Single-threaded.
The masters are timed in turns within each round (the order rotating), and
the ratios are per round: on a shared machine, timing one master after the
other moved the ratio by more than the gap to the target.
"""

import argparse
import json
import os
import pathlib
import statistics
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
import _cosim  # noqa: E402

H = 1e-4
RECORD = ["bearing_y1", "bearing_y4", "bearing_z1", "bearing_z4"]
DECIMATION = 10


def bench_cosim(tmp, seconds):
    f = _cosim.scenario(tmp / "speed.toml", name="speed", duration_s=seconds, step_s=H, format="csv",
                        record=RECORD, decimation=DECIMATION)
    _cosim.cosim_bin()  # builds cosim if out of date: not part of the run
    t0 = time.perf_counter()
    _cosim.run("run", f, "--out", tmp / "out", "--jobs", "1")
    wall = time.perf_counter() - t0
    side = json.loads((tmp / "out" / "speed.json").read_text())
    return seconds / side["loop_wall_time_s"], seconds / wall


def bench_fmpy(seconds):
    """The loop of _cosim.fmpy_loop, timed without instantiation."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    import numpy as np

    slaves, v = {}, {}
    for role, name in (("plant", "RotorAmb"), ("controller", "AmbController")):
        path = str(_cosim.fmu(2, name))
        md = read_model_description(path)
        v[role] = {x.name: x.valueReference for x in md.modelVariables}
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=role)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves[role] = s
    plant, ctrl = slaves["plant"], slaves["controller"]
    y_out = [v["plant"][f"bearing_{a}"] for a in _cosim.AXES]
    y_in = [v["controller"][f"bearing_{a}"] for a in _cosim.AXES]
    i_out = [v["controller"][f"current_{a}"] for a in _cosim.AXES]
    i_in = [v["plant"][f"current_{a}"] for a in _cosim.AXES]
    steps = round(seconds / H)
    out = np.empty((steps // DECIMATION + 1, len(RECORD)))
    t0 = time.perf_counter()
    for k in range(steps):
        t = k * H
        plant.setReal(i_in, ctrl.getReal(i_out))
        plant.doStep(t, H)
        y = plant.getReal(y_out)
        ctrl.setReal(y_in, y)
        ctrl.doStep(t, H)
        if (k + 1) % DECIMATION == 0:
            out[(k + 1) // DECIMATION] = y
    wall = time.perf_counter() - t0
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return seconds / wall


def bench_ecos(tmp, seconds):
    from ecospy import EcosSimulation

    f = _cosim.scenario(tmp / "ecos.toml", name="ecos", duration_s=seconds, step_s=H, ordering="jacobi")
    ssp = tmp / "ecos.ssp"
    _cosim.run("ssp", "--out", ssp, "--campaign", f)
    sim = EcosSimulation(ssp_path=str(ssp), step_size=H)
    sim.add_csv_writer(str(tmp / "ecos.csv"), identifiers=[f"plant::{r}" for r in RECORD], decimation_factor=DECIMATION)
    sim.init(0.0, parameter_set="ecos")
    steps = round(seconds / H)
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    sim.terminate()
    sim.free()
    return seconds / wall


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seconds", type=float, default=5.0, help="simulated seconds for cosim and ecos (fmpy: a tenth)")
    p.add_argument("--rounds", type=int, default=5, help="interleaved rounds (each times every master once)")
    a = p.parse_args()
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    rows = []
    with tempfile.TemporaryDirectory(prefix="cosim-speed-") as d:
        tmp = pathlib.Path(d)
        for r in range(a.rounds):
            # the masters take turns within a round, so a load drift on this
            # shared machine hits all three alike; the order rotates per round
            order = ["cosim", "fmpy", "ecos"][r % 3:] + ["cosim", "fmpy", "ecos"][:r % 3]
            got = {}
            for m in order:
                sub = tmp / f"r{r}-{m}"
                sub.mkdir()
                if m == "cosim":
                    got["cosim"], got["e2e"] = bench_cosim(sub, a.seconds)
                elif m == "fmpy":
                    got["fmpy"] = bench_fmpy(a.seconds / 10)
                else:
                    got["ecos"] = bench_ecos(sub, a.seconds)
            rows.append(got)
            print(f"round {r + 1}: cosim {got['cosim']:7.2f}  fmpy {got['fmpy']:6.2f}  ecos {got['ecos']:6.2f}"
                  f"  -> {got['cosim'] / got['fmpy']:5.1f}x fmpy, {got['cosim'] / got['ecos']:4.1f}x ecos", flush=True)
    med = lambda xs: statistics.median(xs)  # noqa: E731
    rf = [g["cosim"] / g["fmpy"] for g in rows]
    re = [g["cosim"] / g["ecos"] for g in rows]
    print("master                  simulated s per wall s (median over rounds)")
    print(f"cosim (Rust), loop      {med([g['cosim'] for g in rows]):10.2f}")
    print(f"cosim (Rust), end-to-end{med([g['e2e'] for g in rows]):10.2f}")
    print(f"fmpy Python loop        {med([g['fmpy'] for g in rows]):10.2f}")
    print(f"ecospy (ecos, Jacobi)   {med([g['ecos'] for g in rows]):10.2f}")
    print(f"ratio cosim/fmpy  (loop) median {med(rf):5.1f}, min {min(rf):5.1f}, max {max(rf):5.1f}")
    print(f"ratio cosim/ecos  (loop) median {med(re):5.1f}, min {min(re):5.1f}, max {max(re):5.1f}")


if __name__ == "__main__":
    main()
