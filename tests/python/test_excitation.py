"""The AMB as exciter (issue 13): the controller FMU's test signal through a
third-party master, the ISO 14839-3 sensitivity test through cosim and
`diagnose sensitivity`, the measured FRFs against the model, and bad input.

References: the continuous loop's sensitivity peak of `diagnose controller`
(a Hessenberg frequency response of the broken loop, a code path the
measurement does not use), numpy's FFT on fmpy's samples.
"""

import json
import pathlib

import numpy as np
import pytest

import _cosim
from diagnose_bin import diagnose, diagnose_json

ROOT = pathlib.Path(__file__).resolve().parents[2]


def model_peak(axis="y1"):
    """The continuous loop's sensitivity peak and its frequency at the running speed."""
    report = diagnose_json("controller")
    at_speed = [m for m in report["margins"] if m["speed_rad_s"] == 315.0][0]
    a = [x for x in at_speed["axes"] if x["axis"] == axis][0]
    return a["sensitivity_peak"], a["sensitivity_peak_hz"]


def test_fmpy_measures_the_sensitivity_peak_of_the_model():
    # Noise-free loop on fmpy with the generator on y4: a multisine of every
    # 5 Hz harmonic from 150 to 280 Hz around the peak, 1.6 s to settle
    # (slowest pole -6.6 1/s), then one period of 0.2 s. Gauss-Seidel at
    # h = 1e-4: the sampled loop is within 0.2 % of the continuous one there.
    h, period, settle = 1e-4, 0.2, 1.6
    n_period = round(period / h)
    steps = round(settle / h) + n_period
    ctrl = {"excitation_kind": 1, "excitation_axis": 1, "excitation_amplitude_a": 0.05,
            "excitation_f_min_hz": 150.0, "excitation_f_max_hz": 280.0, "excitation_period_s": period,
            "excitation_lines": 200, "excitation_seed": 5}
    plant = {"noise_intensity_n2_s": 0.0, "sensor_noise_m2_s": 0.0}
    t, out = _cosim.fmpy_loop(h, steps, plant_params=plant, controller_params=ctrl, record=("current_y4", "current_y1"),
                              record_controller=("injected_y4", "injected_y1"))
    i_y4, i_y1, e_y4, e_y1 = out[-n_period:].T
    assert np.all(e_y1 == 0.0) and np.abs(e_y4).max() <= 0.05 * 1.01
    assert np.abs(e_y4).max() > 0.045
    E, I = np.fft.rfft(e_y4), np.fft.rfft(i_y4)
    k = np.arange(round(150 * period), round(280 * period) + 1)
    # Power on the lines only.
    off = np.setdiff1d(np.arange(1, len(E)), k)
    assert np.abs(E[off]).max() < 1e-9 * np.abs(E[k]).min()
    s = np.abs(I[k] / E[k])
    peak, peak_hz = model_peak("y4")
    j = int(np.argmax(s))
    print(f"fmpy: |S| peak {s[j]:.5f} at {k[j] / period} Hz; model {peak:.5f} at {peak_hz:.2f} Hz")
    assert abs(s[j] / peak - 1) < 0.005
    assert abs(k[j] / period - peak_hz) <= 5.0


@pytest.fixture(scope="module")
def iso_test(tmp_path_factory):
    """scenarios/sensitivity.toml as shipped: four 20 s multisine tests."""
    out = tmp_path_factory.mktemp("sensitivity")
    _cosim.run("run", ROOT / "scenarios" / "sensitivity.toml", "--out", out)
    return out


def test_iso_test_grades_each_axis_within_two_percent_of_the_model(iso_test):
    peak, _ = model_peak()
    graded = diagnose_json("sensitivity", str(iso_test))["axes"]
    assert sorted(a["axis"] for a in graded) == ["y1", "y4", "z1", "z4"]
    for a in graded:
        print(f"{a['axis']}: measured {a['peak']:.4f} ({a['peak_low']:.4f}..{a['peak_high']:.4f}) at "
              f"{a['peak_frequency_hz']} Hz, model {a['model_peak']:.4f}, sampled {a['model_peak_sampled']:.4f}, "
              f"model in CI on {a['model_inside_ci']}/{a['lines']} lines")
        assert a["model_peak"] == pytest.approx(peak, rel=1e-12)
        assert abs(a["peak"] / peak - 1) < 0.02
        assert a["zone"] == "A" and a["model_zone"] == "A"
        # 0.15 A of test current beside the control current stays within the bias current.
        assert a["warning"] is None
        assert a["peak_low"] <= a["model_peak_on_lines"] <= a["peak_high"] * 1.01
        # The 95 % circles hold the model on about 95 % of the lines.
        assert a["model_inside_ci"] >= 0.85 * a["lines"]


def test_measured_frfs_equal_the_model_within_their_confidence(iso_test):
    inside = lines = 0
    for axis in ["y1", "y4", "z1", "z4"]:
        run = iso_test / f"sensitivity-{axis}.csv"
        for out in [f"bearing_{axis}", f"current_{axis}"]:
            r = diagnose_json("frf", str(run), "--input", f"controller.injected_{axis}", "--output", out)["runs"][0]
            assert r["n_averages"] == 19 and r["window"] == "rectangular"
            assert len(r["lines"]) == 40
            inside += r["model_inside_ci"]["inside"]
            lines += r["model_inside_ci"]["lines"]
    print(f"model inside the measured 95 % circle on {inside} of {lines} lines")
    assert 0.88 * lines <= inside <= lines


def test_frf_plot_and_sensitivity_plot_are_written(iso_test, tmp_path):
    run = iso_test / "sensitivity-y1.csv"
    diagnose("frf", str(run), "--input", "controller.injected_y1", "--output", "bearing_y1", "--plot", str(tmp_path / "frf.svg"))
    diagnose("sensitivity", str(iso_test), "--plot", str(tmp_path / "s.svg"))
    for f in ["frf.svg", "s.svg"]:
        text = (tmp_path / f).read_text()
        assert text.startswith("<svg") and "<circle" in text


def test_bad_requests_name_the_problem(iso_test, tmp_path):
    run = iso_test / "sensitivity-y1.csv"
    r = diagnose("frf", str(run), "--input", "controller.injected_y1", "--output", "d2_y", check=False)
    assert r.returncode == 2 and "d2_y" in r.stderr and "panicked" not in r.stderr
    r = diagnose("frf", str(run), "--input", "controller.injected_y1", "--output", "bearing_y1", "--segment", "0.3333", check=False)
    assert r.returncode == 2 and "--segment" in r.stderr and "whole number of the test signal's periods" in r.stderr
    # A passive run has no test signal.
    passive = _cosim.scenario(tmp_path / "p.toml", duration_s=1.0, format="csv", record=["bearing_*", "current_*"])
    _cosim.run("run", passive, "--out", tmp_path / "p")
    r = diagnose("sensitivity", str(next((tmp_path / "p").glob("*.csv"))), check=False)
    assert r.returncode == 2 and "no test signal" in r.stderr
    side = json.loads((iso_test / "sensitivity-y1.json").read_text())
    assert side["excitation"]["injection_point"].startswith("controller output")
    assert side["excitation"]["input_signal"] == "controller.injected_y1"


def test_a_test_beyond_the_bias_current_is_named(tmp_path):
    """A test current whose peak plus the control current exceeds the bias
    current (0.307 A) would drive one coil below zero on a real bearing: the
    linear plant runs on, and diagnose says so for the run, on stderr and in
    its JSON. The current limit is raised so that cosim accepts the test; the
    band sits where the loop amplifies the injected current (|S| > 1 near the
    bending modes), so the coil current exceeds the test current's peak."""
    lines = [f"fmi_version = 2",
             f"plant_fmu = {json.dumps(str(_cosim.fmu(2, 'RotorAmb')))}",
             f"controller_fmu = {json.dumps(str(_cosim.fmu(2, 'AmbController')))}",
             'name = "strong"', "seed = 5", 'format = "csv"', "decimation = 4",
             'excitation = { axis = "z1", kind = "multisine", amplitude_a = 0.3, band_hz = [250.0, 450.0], '
             'period_s = 0.5, periods = 4, lines = 10, current_limit_a = 0.4 }']
    (tmp_path / "s.toml").write_text("\n".join(lines) + "\n")
    _cosim.run("run", tmp_path / "s.toml", "--out", tmp_path / "out")
    run = str(tmp_path / "out" / "strong.csv")
    r = diagnose("frf", run, "--input", "controller.injected_z1", "--output", "bearing_z1")
    assert "warning: strong: the coil current of z1 peaked at" in r.stderr
    assert "beyond the bias current 0.3070 A" in r.stderr
    got = diagnose_json("frf", run, "--input", "controller.injected_z1", "--output", "bearing_z1")["runs"][0]
    assert "would need a negative current" in got["warning"]
    names, data = _cosim.read_csv(run)
    peak = np.abs(data[:, 1 + names.index("current_z1")]).max()
    assert f"peaked at {peak:.4f} A" in got["warning"]
    graded = diagnose_json("sensitivity", run)["axes"][0]
    assert graded["warning"] == got["warning"]


def test_frf_location_on_the_shipped_excited_cases(tmp_path):
    # A subset of scenarios/excited.toml (plant mesh 4 per segment, the
    # model bank's 3; the shipped rotor file as the model): two healthy
    # baselines, the healthy test, a weak y1 actuator (force factor 0.9)
    # and the paper's s3 fault near d3 (xi 0.7).
    out = tmp_path / "excited"
    only = ["excited-healthy-1", "excited-healthy-2", "excited-healthy-test", "excited-amb-y1-actuator",
            "excited-s3-near-left"]
    _cosim.run("run", ROOT / "scenarios" / "excited.toml", "--out", out, *[a for n in only for a in ("--only", n)])
    runs = json.loads(diagnose("frf-locate", "--json", "--baseline", str(out / "excited-healthy-1.csv"),
                               str(out / "excited-healthy-2.csv"), "--", str(out / "excited-healthy-test.csv"),
                               str(out / "excited-amb-y1-actuator.csv"),
                               str(out / "excited-s3-near-left.csv")).stdout)["runs"]
    healthy, actuator, shaft = (r["fit"] for r in runs)
    for r in runs:
        print(r["verdict"], "| truth:", r["truth"], "| delta J", round(r["fit"]["delta_j"], 1))
    assert not healthy["detected"]
    assert actuator["detected"] and actuator["suspect"] == {"kind": "bearing", "axis": "y1", "component": "actuator"}
    assert abs(actuator["severity"] - 0.9) < 0.02
    side = json.loads((out / "excited-s3-near-left.json").read_text())
    assert shaft["detected"] and shaft["suspect"]["segment"] == "s3"
    assert abs(shaft["suspect"]["centre_m"] - side["fault"]["centre_m"]) <= 0.025
    assert abs(shaft["severity"] - 0.7) < 0.05
    # A baseline that is not a record is refused with exit code 2.
    r = diagnose("frf-locate", "--baseline", str(out / "excited-healthy-1.csv"),
                 str(ROOT / "scenarios" / "excited.toml"), "--", str(out / "excited-healthy-test.csv"), check=False)
    assert r.returncode == 2 and "panicked" not in r.stderr


def test_four_axes_at_once_grade_like_four_tests(tmp_path):
    """scenarios/sensitivity-all-axes.toml: one 20 s run, the multisine's
    lines dealt to the four axes. Each axis' measured sensitivity is the
    model's within 2 % at its peak and within the 95 % circles on most of its
    own lines; a cross response (bearing_y4 / injected_y1, the y1 loop's
    current felt at the y4 bearing) too. Every line is excited on one axis
    only: the others' injected currents carry no power there."""
    _cosim.run("run", ROOT / "scenarios" / "sensitivity-all-axes.toml", "--out", tmp_path)
    peak, _ = model_peak()
    graded = diagnose_json("sensitivity", str(tmp_path))["axes"]
    assert sorted(a["axis"] for a in graded) == ["y1", "y4", "z1", "z4"]
    for a in graded:
        print(f"{a['axis']}: measured {a['peak']:.4f} ({a['peak_low']:.4f}..{a['peak_high']:.4f}), "
              f"model in CI on {a['model_inside_ci']}/{a['lines']} lines")
        assert abs(a["peak"] / peak - 1) < 0.02
        assert a["zone"] == "A" and a["warning"] is None
        assert a["peak_low"] <= a["model_peak_on_lines"] <= a["peak_high"] * 1.01
        assert a["model_inside_ci"] >= 0.85 * a["lines"]
    run = tmp_path / "sensitivity-all-axes.csv"
    side = json.loads((tmp_path / "sensitivity-all-axes.json").read_text())["excitation"]
    lines = {x["axis"]: x["lines_hz"] for x in side["axes"]}
    assert sorted(lines) == ["y1", "y4", "z1", "z4"]
    every = sorted(f for v in lines.values() for f in v)
    assert every == side["lines_hz"] and len(set(every)) == len(every)
    cross = diagnose_json("frf", str(run), "--input", "controller.injected_y1", "--output", "bearing_y4")["runs"][0]
    assert [l["freq_hz"] for l in cross["lines"]] == pytest.approx(lines["y1"], rel=1e-12)
    assert cross["model_inside_ci"]["inside"] >= 0.85 * cross["model_inside_ci"]["lines"]
    # The other axes put no power on y1's lines.
    import csv as _csv
    with open(run) as f:
        rows = list(_csv.reader(f))
    head = rows[0]
    period = 2500  # samples of 1 s at 2.5 kHz
    for axis in ["y4", "z1", "z4"]:
        x = np.array([float(r[head.index(f"controller.injected_{axis}")]) for r in rows[1 + period:1 + 2 * period]])
        X = np.fft.rfft(x)
        k = [round(f) for f in lines["y1"]]
        assert np.abs(X[k]).max() < 1e-9 * np.abs(X).max()
