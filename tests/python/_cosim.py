"""Shared helpers of the test_cosim_*.py tests and bench/cosim_speed.py:
the cosim binary, the FMUs, scenario files, reading cosim's CSV and MCAP."""

import json
import os
import pathlib
import shutil
import subprocess

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
_BIN = None


def cosim_bin():
    """$COSIM_BIN, else target/release/cosim (built here if out of date)."""
    global _BIN
    if _BIN is None:
        if os.environ.get("COSIM_BIN"):
            _BIN = os.environ["COSIM_BIN"]
        else:
            cargo = shutil.which("cargo") or os.path.expanduser("~/.cargo/bin/cargo")
            subprocess.run([cargo, "build", "--release", "--quiet", "-p", "cosim"], cwd=ROOT, check=True)
            _BIN = str(TARGET / "release" / "cosim")
    return _BIN


def fmu(version, name):
    path = TARGET / "fmu" / f"fmi{version}" / f"{name}.fmu"
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: run `cargo xtask fmu` first")
    return path


def scenario(path, version=2, **fields):
    """Writes a single-scenario TOML file; `plant`/`controller` are dicts."""
    lines = [f"fmi_version = {version}",
             f"plant_fmu = {json.dumps(str(fmu(version, 'RotorAmb')))}",
             f"controller_fmu = {json.dumps(str(fmu(version, 'AmbController')))}"]
    tables = {k: fields.pop(k) for k in ("plant", "controller") if k in fields}
    for k, v in fields.items():
        lines.append(f"{k} = {json.dumps(v)}")
    for name, table in tables.items():
        lines.append(f"[{name}]")
        lines.extend(f"{k} = {json.dumps(v)}" for k, v in table.items())
    pathlib.Path(path).write_text("\n".join(lines) + "\n")
    return path


def run(*args, check=True):
    out = subprocess.run([cosim_bin(), *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    if check and out.returncode != 0:
        raise AssertionError(f"cosim {' '.join(map(str, args))} exited {out.returncode}:\n{out.stderr}")
    return out


def read_csv(path):
    """(names without time, array with time in column 0)."""
    with open(path) as f:
        names = [n.strip('"') for n in f.readline().strip().split(",")]
    assert names[0] == "time"
    return names[1:], np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def ros2msg_fields(text):
    """The float64 fields of a ros2msg schema in message order, a nested
    message's as `outer.inner` (`plant.d1_y`), read independently of
    diagnose's parser."""
    sections, current = {"": []}, ""
    lines = iter(text.splitlines())
    for line in lines:
        code = line.split("#")[0].strip()
        if not code:
            continue
        if set(code) == {"="}:
            current = next(lines).split(":", 1)[1].strip()
            sections[current] = []
            continue
        sections[current].append(code.split()[:2])

    def flatten(section, prefix):
        for ty, name in sections[section]:
            if ty == "float64":
                yield prefix + name
            else:  # `pkg/Type` in a field, `pkg/msg/Type` in its definition's header
                yield from flatten(ty.replace("/", "/msg/"), prefix + name + ".")
    return list(flatten("", ""))


def _attr(obj, dotted):
    for part in dotted.split("."):
        obj = getattr(obj, part)
    return obj


def read_mcap(path):
    """{topic: (times, log_times, {field: array})}, schemas {topic: dict for
    JSON Schema, or the ros2msg text}, metadata {name: dict}, columns
    {csv header: (topic, field)}. CDR messages are decoded by Foxglove's own
    ROS 2 decoder (mcap-ros2-support), from the channel's ros2msg schema."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    topics, schemas, metadata, columns = {}, {}, {}, {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        factory, decoders = DecoderFactory(), {}
        rows = {}
        for schema, channel, message in reader.iter_messages():
            if channel.message_encoding == "json":
                assert schema.encoding == "jsonschema"
                values = json.loads(message.data)
                fields = [k for k in values if k != "time"]
            else:
                assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
                if schema.id not in decoders:
                    decoders[schema.id] = factory.decoder_for(channel.message_encoding, schema)
                decoded = decoders[schema.id](message.data)
                names = ros2msg_fields(schema.data.decode())
                values = {k: _attr(decoded, k) for k in names}
                fields = [k for k in names if k != "time"]
            if channel.topic not in schemas:
                schemas[channel.topic] = json.loads(schema.data) if schema.encoding == "jsonschema" else schema.data.decode()
                for header, field in zip(json.loads(channel.metadata["csv_columns"]), fields):
                    columns[header] = (channel.topic, field)
            rows.setdefault(channel.topic, []).append((message.log_time, values))
        for m in reader.iter_metadata():
            metadata[m.name] = dict(m.metadata)
    for topic, msgs in rows.items():
        fields = [k for k in msgs[0][1] if k != "time"]
        topics[topic] = (np.array([m["time"] for _, m in msgs]), np.array([t for t, _ in msgs]),
                         {k: np.array([m[k] for _, m in msgs]) for k in fields})
    return topics, schemas, metadata, columns


AXES = ["y1", "y4", "z1", "z4"]


def fmpy_loop(h, steps, plant_params=None, controller_params=None, seed=1, record=("d2_y",), ordering="gauss-seidel",
              record_controller=()):
    """The closed loop as a plain Python master on fmpy (FMI 2): the same
    exchange as cosim, t_k = k * h. Returns times and the recorded plant
    outputs, then the recorded controller outputs (rows: t_0..t_steps)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    slaves, vrs = {}, {}
    for role, name, params in (("plant", "RotorAmb", dict(plant_params or {}, noise_seed=seed)),
                               ("controller", "AmbController", controller_params or {})):
        path = str(fmu(2, name))
        md = read_model_description(path)
        v = {x.name: x for x in md.modelVariables}
        s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=md.coSimulation.modelIdentifier, instanceName=role)
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        for k, val in params.items():
            (s.setInteger if v[k].type == "Integer" else s.setReal)([v[k].valueReference], [val])
        s.enterInitializationMode()
        s.exitInitializationMode()
        slaves[role], vrs[role] = s, v
    plant, ctrl = slaves["plant"], slaves["controller"]
    y_out = [vrs["plant"][f"bearing_{a}"].valueReference for a in AXES]
    y_in = [vrs["controller"][f"bearing_{a}"].valueReference for a in AXES]
    i_out = [vrs["controller"][f"current_{a}"].valueReference for a in AXES]
    i_in = [vrs["plant"][f"current_{a}"].valueReference for a in AXES]
    rec = [vrs["plant"][n].valueReference for n in record]
    rec_c = [vrs["controller"][n].valueReference for n in record_controller]
    out = np.empty((steps + 1, len(rec) + len(rec_c)))

    def sample():
        return list(plant.getReal(rec)) + (list(ctrl.getReal(rec_c)) if rec_c else [])

    out[0] = sample()
    for k in range(steps):
        t = k * h
        if ordering == "gauss-seidel":
            plant.setReal(i_in, ctrl.getReal(i_out))
            plant.doStep(t, h)
            ctrl.setReal(y_in, plant.getReal(y_out))
            ctrl.doStep(t, h)
        else:
            i, y = ctrl.getReal(i_out), plant.getReal(y_out)
            plant.setReal(i_in, i)
            ctrl.setReal(y_in, y)
            plant.doStep(t, h)
            ctrl.doStep(t, h)
        out[k + 1] = sample()
    for s in slaves.values():
        s.terminate()
        s.freeInstance()
    return np.arange(steps + 1) * h, out


def ecos_loop(ssp, parameter_set, h, steps, record=("plant::d2_y",)):
    """Runs an SSP with ecospy (ecos steps every FMU with the start-of-step
    values, i.e. Jacobi). Returns ecos' times and the recorded values."""
    from ecospy import EcosSimulation

    sim = EcosSimulation(ssp_path=str(ssp), step_size=h)
    sim.init(0.0, parameter_set=parameter_set)
    times, rows = [sim.get_time()], [[sim.get_real(r) for r in record]]
    for _ in range(steps):
        sim.step()
        times.append(sim.get_time())
        rows.append([sim.get_real(r) for r in record])
    sim.terminate()
    sim.free()
    return np.array(times), np.array(rows)
