"""cosim's result files: CSV (fmpy's convention) and MCAP (binary ROS 2
CDR channels decoded by Foxglove's decoder, or JSON Schema channels;
metadata record) hold the same values, and the sidecar tells the
truth about the run (parameters, GUIDs, seed, fault, completeness).

Needs the FMUs (`cargo xtask fmu`); builds `cosim` (release) if needed."""

import json

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.util import read_csv as fmpy_read_csv

import _cosim
from diagnose_bin import diagnose

RECORD = ["d*_y", "d*_z", "d2_vy", "bearing_*", "current_*", "controller.x_y1_*", "plant.current_y1"]


@pytest.fixture(scope="module", params=["cdr", "json"])
def result(tmp_path_factory, request):
    d = tmp_path_factory.mktemp(f"outputs-{request.param}")
    f = _cosim.scenario(d / "agree.toml", name="agree", duration_s=0.05, seed=11, decimation=2,
                        format="both", record=RECORD, plant={"sensor_noise_m2_s": 1e-14},
                        mcap_encoding=request.param)
    _cosim.run("run", f, "--out", d / "out")
    return d / "out"


def test_csv_and_mcap_hold_identical_values(result):
    names, csv = _cosim.read_csv(result / "agree.csv")
    topics, _, _, columns = _cosim.read_mcap(result / "agree.mcap")
    assert set(columns) == set(names)
    if "/cosim" in topics:  # binary: one channel, one nested message per FMU
        assert columns["current_y1"] == ("/cosim", "controller.current_y1")
        assert columns["plant.current_y1"] == ("/cosim", "plant.current_y1")
    else:
        assert columns["current_y1"] == ("/controller", "current_y1") and columns["plant.current_y1"] == ("/plant", "current_y1")
    assert csv.shape == (251, len(names) + 1)  # t = 0 and every 2nd of 500 steps
    # t_k = k * h computed as k as f64 * h, here with k = 0, 2, 4, ...
    assert np.array_equal(csv[:, 0], np.arange(0, 501, 2) * 1e-4)
    for topic, (times, log_times, _) in topics.items():
        assert np.array_equal(times, csv[:, 0]), topic
        assert np.array_equal(log_times, np.round(csv[:, 0] * 1e9).astype(np.int64)), topic
    for j, name in enumerate(names):
        topic, field = columns[name]
        assert np.array_equal(topics[topic][2][field], csv[:, j + 1]), name
    assert np.abs(csv[:, 1:]).max() > 0  # noise and unbalance move the rotor


def test_csv_header_follows_fmpy(result):
    names, _ = _cosim.read_csv(result / "agree.csv")
    assert names[:4] == ["d1_y", "d2_y", "d3_y", "d4_y"]
    assert "controller.x_y1_6" in names and "plant.current_y1" in names
    traj = fmpy_read_csv(result / "agree.csv")
    assert traj.dtype.names[0] == "time" and traj.dtype.names[1:] == tuple(names)


def test_mcap_schemas_and_metadata(result):
    topics, schemas, metadata, _ = _cosim.read_mcap(result / "agree.mcap")
    binary = isinstance(next(iter(schemas.values())), str)
    assert set(topics) == ({"/cosim"} if binary else {"/plant", "/controller"})
    for topic, schema in schemas.items():
        if isinstance(schema, str):  # ros2msg: float64 fields, units in the comments, one nested message per FMU
            lines = [line.split("#")[0].split() for line in schema.splitlines() if line.split("#")[0].strip()]
            assert lines[:3] == [["float64", "time"], ["cosim/Plant", "plant"], ["cosim/Controller", "controller"]]
            fields = [k for k in topics[topic][2]]
            assert _cosim.ros2msg_fields(schema) == ["time", *fields]
            assert all(f.split(".")[0] in ("plant", "controller") for f in fields)
            assert all(line[0] == "float64" for line in lines[3:] if not line[0].startswith(("=", "MSG:")))
            continue
        assert schema["type"] == "object"
        assert set(schema["properties"]) == {"time", *topics[topic][2]}
        assert all(p["type"] == "number" for p in schema["properties"].values())
    d1 = schemas["/cosim" if binary else "/plant"]
    assert "[m]" in (next(line for line in d1.splitlines() if " d1_y " in line) if isinstance(d1, str)
                     else d1["properties"]["d1_y"]["description"])
    meta = metadata["cosim"]
    assert meta["name"] == "agree" and meta["seed"] == "11"
    assert json.loads(meta["scenario"])["seed"] == 11
    assert json.loads(meta["fault"]) is None


def test_sidecar(result):
    side = json.loads((result / "agree.json").read_text())
    assert side["complete"] is True and side["error"] is None
    assert side["seed"] == 11 and side["parameters"]["plant"]["noise_seed"] == 11
    assert side["parameters"]["plant"]["sensor_noise_m2_s"] == 1e-14
    assert side["parameters"]["controller"]["sensor_gain_v_m"] == 19000.0
    md = read_model_description(str(_cosim.fmu(2, "RotorAmb")))
    assert side["fmus"]["plant"]["guid"] == md.guid
    assert side["tool"]["name"] == "cosim" and side["fault"] is None
    assert side["steps"] == 500 and side["rows"] == 251
    assert side["outputs"] == {"csv": "agree.csv", "mcap": "agree.mcap"}


@pytest.mark.parametrize("version", [2, 3])
def test_sidecar_names_the_true_fault(tmp_path, version):
    f = _cosim.scenario(tmp_path / "f.toml", version, name="f", duration_s=0.001, format="mcap", mcap_compression="none",
                        plant={"fault_segment": 2, "fault_position": 3, "fault_xi_s": 0.7, "fault_xi_b": 0.7, "fault_length_m": 0.02})
    _cosim.run("run", f, "--out", tmp_path)
    side = json.loads((tmp_path / "f.json").read_text())
    fault = side["fault"]
    assert {k: fault[k] for k in ("kind", "segment", "position", "placed_by", "length_m", "xi_s", "xi_b")} == \
        {"kind": "shaft", "segment": "s2", "position": "near-right", "placed_by": "paper", "length_m": 0.02, "xi_s": 0.7, "xi_b": 0.7}
    # near-right of s2 = [0.28, 0.30] m on the default rotor (d3 at 0.30 m).
    assert fault["start_m"] == pytest.approx(0.28, abs=1e-12) and fault["centre_m"] == pytest.approx(0.29, abs=1e-12)
    assert side["faults"] == [fault]
    key = "guid" if version == 2 else "instantiation_token"
    assert side["fmus"]["controller"][key].startswith("{")
    topics, _, _, _ = _cosim.read_mcap(tmp_path / "f.mcap")
    assert len(topics["/cosim"][0]) == 11


def test_sidecar_places_a_fault_given_by_its_start_and_an_amb_fault(tmp_path):
    """A zone placed by fault_start_m gets its segment and nearest paper place
    (it was reported as healthy before); an AMB fault is a second true fault."""
    f = _cosim.scenario(tmp_path / "g.toml", 2, name="g", duration_s=0.001, format="csv",
                        plant={"fault_segment": 1, "fault_position": 0, "fault_start_m": 0.2, "fault_length_m": 0.03,
                               "fault_xi_s": 0.8, "fault_xi_b": 0.8, "shaft_elements_s2": 3,
                               "amb_fault_axis": 3, "amb_fault_sensor_gain": 1.05})
    _cosim.run("run", f, "--out", tmp_path)
    side = json.loads((tmp_path / "g.json").read_text())
    shaft, bearing = side["faults"]
    # [0.20, 0.23] m lies in s2 = [0.15, 0.30]; its centre 0.215 is nearest the centre place (0.225).
    assert (shaft["kind"], shaft["segment"], shaft["position"], shaft["placed_by"]) == ("shaft", "s2", "centre", "start")
    assert shaft["start_m"] == 0.2 and shaft["length_m"] == 0.03 and shaft["xi_b"] == 0.8
    assert bearing == {"kind": "bearing", "axis": "z1", "force_factor": 1.0, "sensor_gain": 1.05, "sensor_offset_m": 0.0}
    assert side["fault"] == shaft and side["fault_error"] is None


def _layout(path):
    """(chunk indexes, statistics) of an MCAP file's summary."""
    from mcap.reader import make_reader
    with open(path, "rb") as f:
        s = make_reader(f).get_summary()
    return s.chunk_indexes, s.statistics


@pytest.mark.parametrize("encoding", ["cdr", "json"])
def test_mcap_indexes_are_all_or_nothing(tmp_path, encoding):
    """By default a record that a reader can load whole has no chunk and no
    message indexes (16 bytes per message saved); `mcap_index = true` writes
    both. Either is a layout Foxglove's TypeScript reader accepts: it reads a
    file without chunk indexes from the start, and refuses a chunk index of a
    chunk with messages but without message indexes. The two files hold the
    same messages, and diagnose reads the same correlations from both."""
    files = {}
    for index in (None, True):
        name = f"i{index}"
        extra = {} if index is None else {"mcap_index": index}
        f = _cosim.scenario(tmp_path / f"{name}.toml", name=name, duration_s=0.05, seed=3, format="mcap",
                            record=RECORD, mcap_encoding=encoding, **extra)
        _cosim.run("run", f, "--out", tmp_path / "out")
        files[index] = tmp_path / "out" / f"{name}.mcap"
        scenario = json.loads((tmp_path / "out" / f"{name}.json").read_text())["scenario"]
        # Unset stays out of the sidecar (older cases keep their fingerprints).
        assert scenario.get("mcap_index") == index and ("mcap_index" in scenario) == (index is not None)
    rows = 501
    per_row = 1 if encoding == "cdr" else 2  # messages: one per time, or one per FMU
    chunks, stats = _layout(files[None])
    assert chunks == [] and stats.message_count == per_row * rows
    chunks, stats = _layout(files[True])
    assert stats.message_count == per_row * rows and len(chunks) >= 1
    with_messages = [c for c in chunks if c.message_end_time > 0]
    assert with_messages, "the indexed file's chunks hold the messages"
    for c in chunks:
        # Foxglove: a chunk index without message indexes must have zero times (no messages).
        assert c.message_index_length > 0 or (c.message_start_time == 0 and c.message_end_time == 0)
    assert all(c.message_index_offsets for c in with_messages)
    # Each message's index entry is 16 bytes (time, offset) outside the chunks.
    saved = files[True].stat().st_size - files[None].stat().st_size
    assert saved >= 16 * per_row * rows
    a, b = _cosim.read_mcap(files[None]), _cosim.read_mcap(files[True])
    for topic in a[0]:
        assert np.array_equal(a[0][topic][0], b[0][topic][0])
        for field, values in a[0][topic][2].items():
            assert np.array_equal(values, b[0][topic][2][field]), (topic, field)
    corr = [json.loads(diagnose("correlate", str(p), "--signals", "d1_y,d2_y", "--lags", "20", "--json").stdout)
            for p in (files[None], files[True])]
    for c in corr:
        c.pop("run")  # the file's path
    assert corr[0] == corr[1] and corr[0]["n"] == rows
