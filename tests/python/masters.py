"""The RotorAmb + AmbController loop run by two third-party masters.

- libcosim (libcosimpy 0.0.6, libcosim 0.11.2), FMI 2 only: the system is
  built programmatically (`CosimExecution.from_step_size`, `add_local_slave`,
  `connect_real_variables`, initial values) or loaded from an SSP
  (`CosimExecution.from_ssp_file`).
- ecos (ecospy 0.7.2), FMI 2 and FMI 3: `EcosSimulationStructure`
  (`add_model`, `make_real_connection`, a parameter set) or an SSP
  (`EcosSimulation(ssp_path=...)`).

Exchange semantics, from the tools' sources (not guessed):

- libcosim `fixed_step_algorithm::do_step`: every slave steps from the same
  `currentT` (thread pool), then `calculate_and_transfer()` copies every
  connection: Jacobi. Time is an integer nanosecond clock; the FMU gets
  `to_double_time_point(t)` and `to_double_duration(dt, t) = t_{k+1} - t_k`
  in double (`cosim/time.hpp`, `fmi::v2::slave_instance::do_step`), so `h`
  varies in its last bits from step to step.
- ecos `fixed_step_algorithm::step`: every instance does apply_sets, step,
  apply_gets (in parallel), then `simulation::step` transfers every
  connection: Jacobi. Time accumulates, `t_{k+1} = t_k + h` in double.

`fmpy_master.closed_loop(..., ordering="jacobi", clock="ns" | "sum")`
reproduces each exactly. Recorded per step: the plant's bearing sensors and
the controller's currents after the step (what the master transferred).

Each run is meant to be executed in a subprocess (the two tools bundle their
own native libraries; a crash must not take pytest down):

    python tests/python/masters.py libcosim --fmi 2 --steps 2000 --h 1e-4 --out r.npz [--ssp x.ssp]
    python tests/python/masters.py ecos --fmi 3 --steps 2000 --h 1e-4 --out r.npz [--ssp x.ssp]
"""

import argparse
import json

import numpy as np

import fmpy_master as M

AXES = M.AXES
PARAMETER_SET = "initialValues"


def _record(n):
    return {s: np.zeros(n) for s in M.SENSORS + M.CURRENTS}


def run_libcosim(version, n, h, plant_params=None, ctrl_params=None, ssp=None):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    assert version == "fmi2", "libcosim 0.11 imports FMI 1 and 2 only"
    # FMI Library (inside libcosim) logs a spurious error for the `time`
    # variable (causality independent, no start): modelon-community/fmi-library#21.
    log_output_level(CosimLogLevel.FATAL)
    h_ns = int(round(h * 1e9))
    if ssp is None:
        ex = CosimExecution.from_step_size(step_size=h_ns)
        p = ex.add_local_slave(CosimLocalSlave(fmu_path=str(M.fmu_path(version, "RotorAmb")), instance_name="plant"))
        c = ex.add_local_slave(CosimLocalSlave(fmu_path=str(M.fmu_path(version, "AmbController")), instance_name="ctrl"))
        assert p >= 0 and c >= 0
    else:
        ex = CosimExecution.from_ssp_file(str(ssp), step_size=h_ns)
        idx = {s.name.decode(): s.index for s in ex.slave_infos()}
        # ssp_fixture names the controller "ctrl", `cosim ssp` "controller".
        p, c = idx["plant"], idx["ctrl"] if "ctrl" in idx else idx["controller"]
    pv = {v.name.decode(): v for v in ex.slave_variables(p)}
    cv = {v.name.decode(): v for v in ex.slave_variables(c)}
    if ssp is None:
        for slave, table, params in ((p, pv, plant_params), (c, cv, ctrl_params)):
            for name, value in (params or {}).items():
                if isinstance(value, int):
                    assert ex.integer_initial_value(slave, table[name].reference, value)
                else:
                    assert ex.real_initial_value(slave, table[name].reference, float(value))
        for a in AXES:
            assert ex.connect_real_variables(p, pv[f"bearing_{a}"].reference, c, cv[f"bearing_{a}"].reference) == 0
            assert ex.connect_real_variables(c, cv[f"current_{a}"].reference, p, pv[f"current_{a}"].reference) == 0
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    out = _record(n)
    svr = [pv[s].reference for s in M.SENSORS]
    cvr = [cv[s].reference for s in M.CURRENTS]
    for k in range(n):
        assert ex.step(1), f"libcosim step {k} failed"
        for s, v in zip(M.SENSORS, obs.last_real_values(p, svr)):
            out[s][k] = v
        for s, v in zip(M.CURRENTS, obs.last_real_values(c, cvr)):
            out[s][k] = v
    out["t"] = np.array([ex.status().current_time * 1e-9])
    if ssp is not None:
        # The SSP sets the parameters; `plant_params` only names the ones to
        # read back (`param:NAME`), so a caller can see that libcosim applied them.
        for name, value in (plant_params or {}).items():
            read = obs.last_integer_values if isinstance(value, int) else obs.last_real_values
            out[f"param:{name}"] = np.array(read(p, [pv[name].reference]))
    return out


def run_ecos(version, n, h, plant_params=None, ctrl_params=None, ssp=None):
    from ecospy import EcosLib, EcosSimulation, EcosSimulationStructure, SimulationListener

    EcosLib.set_log_level("warn")
    if ssp is None:
        ss = EcosSimulationStructure()
        ss.add_model("plant", str(M.fmu_path(version, "RotorAmb")))
        ss.add_model("ctrl", str(M.fmu_path(version, "AmbController")))
        for a in AXES:
            ss.make_real_connection(f"plant::bearing_{a}", f"ctrl::bearing_{a}")
            ss.make_real_connection(f"ctrl::current_{a}", f"plant::current_{a}")
        params = {f"plant::{k}": v for k, v in (plant_params or {}).items()}
        params.update({f"ctrl::{k}": v for k, v in (ctrl_params or {}).items()})
        if params:
            ss.add_parameter_set(PARAMETER_SET, params)
        sim = EcosSimulation(structure=ss, step_size=h)
    else:
        sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
        params = plant_params or ctrl_params
    out = _record(n)
    k = [0]

    class Recorder(SimulationListener):
        def post(self, info):
            for s in M.SENSORS:
                out[s][k[0]] = sim.get_real(f"plant::{s}")
            for s in M.CURRENTS:
                out[s][k[0]] = sim.get_real(f"ctrl::{s}")
            k[0] += 1

    sim.add_listener("recorder", Recorder())
    assert sim.init(parameter_set=PARAMETER_SET if params else None)
    sim.step(n)
    assert k[0] == n, f"ecos recorded {k[0]} of {n} steps"
    out["t"] = np.array([sim.get_time()])
    if "noise_seed" in (plant_params or {}) and version == "fmi2":
        assert sim.get_integer("plant::noise_seed") == plant_params["noise_seed"]
    sim.terminate()
    sim.free()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("master", choices=["libcosim", "ecos"])
    ap.add_argument("--fmi", type=int, choices=[2, 3], default=2)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--h", type=float, default=1e-4)
    ap.add_argument("--ssp")
    ap.add_argument("--plant-params", default="{}", help="JSON object")
    ap.add_argument("--ctrl-params", default="{}", help="JSON object")
    ap.add_argument("--out", required=True, help=".npz file")
    args = ap.parse_args()
    run = run_libcosim if args.master == "libcosim" else run_ecos
    r = run(f"fmi{args.fmi}", args.steps, args.h, json.loads(args.plant_params), json.loads(args.ctrl_params), args.ssp)
    np.savez(args.out, **r)


if __name__ == "__main__":
    main()
