"""FRF-based fault location (issue 13, item 4) over machines unlike the model.

Per machine (a seed): the plant's shaft stiffness, disc masses, AMB force
constant and speed drawn a few percent off the shipped rotor file, its mesh
[4, 4, 4] (the model bank's is [3, 3, 3]), its own noise seeds. Runs, all the
ISO test signal of scenarios/sensitivity.toml on axis y1 (20 s: one settling
and 19 averaged periods of 1 s, 40 lines 20-1000 Hz, 0.15 A):
two healthy baselines, one healthy test, the nine paper faults at
xi = 0.7, 0.9 and 0.95. `diagnose frf-locate` with the shipped rotor file as
the model; scored as the robustness study scores (segment; centre within
25 mm; xi within 0.05).

    python3 bench/frf_location_study.py               # 10 machines, about 10 min on 2 cores
    python3 bench/frf_location_study.py --no-run      # the tables from bench/data/frf_location_study.json

With `--sensor-noise F` the machines' noise differs too: white bearing-sensor
noise of standard deviation F x 5.7e-6 m per sample (F of the unexcited
bearing signals' standard deviation on the shipped rotor; the model assumes
none, and the controller feeds it back) and the disc force noise intensity
drawn within a factor 2 of the file's; results go to
bench/data/frf_location_study_noise<F>.json.

`--excitation` takes another test signal (a cosim excitation table, e.g. the
four axes at once: `axes = ["y1", "y4", "z1", "z4"]`); `--calibrate` builds
the model bank from the machine's rotor calibrated on six 100 s healthy runs
of normal operation (`diagnose calibrate`) instead of the rotor file.
"""

import argparse
import json
import random
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "bench" / "data" / "frf_location_study.json"
COSIM = ROOT / "target" / "release" / "cosim"
DIAGNOSE = ROOT / "target" / "release" / "diagnose"
XIS = [0.7, 0.9, 0.95]
POSITIONS = {1: "near-left", 2: "centre", 3: "near-right"}
EXCITATION = ('{ axis = "y1", kind = "multisine", amplitude_a = 0.15, band_hz = [20.0, 1000.0], '
              'period_s = 1.0, periods = 19, lines = 40 }')


def nominal(name):
    xml = (ROOT / "modelDescription" / "fmi2" / "RotorAmb.xml").read_text()
    m = re.search(rf'name="{name}".*?start="([^"]+)"', xml, re.S)
    return float(m.group(1))


# Standard deviation of an unexcited bearing signal (bearing_z1, bearing_z4,
# bearing_y4 of a healthy test on machine 1: 5.7e-6 to 6.6e-6 m).
BEARING_STD_M = 5.7e-6
STEP_S = 1e-4


def machine(k, sensor_noise=0.0):
    rng = random.Random(1000 + k)
    p = {"shaft_elements_s1": 4, "shaft_elements_s2": 4, "shaft_elements_s3": 4,
         "shaft_youngs_modulus_pa": nominal("shaft_youngs_modulus_pa") * (1 + rng.uniform(-0.03, 0.03)),
         "amb_force_constant_n_m2_a2": nominal("amb_force_constant_n_m2_a2") * (1 + rng.uniform(-0.03, 0.03)),
         "speed_rad_s": nominal("speed_rad_s") * (1 + rng.uniform(-0.02, 0.02))}
    for d in range(1, 5):
        p[f"d{d}_mass_kg"] = nominal(f"d{d}_mass_kg") * (1 + rng.uniform(-0.02, 0.02))
    if sensor_noise > 0:
        # Drawn after the others, so that each machine is otherwise the same.
        p["noise_intensity_n2_s"] = nominal("noise_intensity_n2_s") * 2 ** rng.uniform(-1, 1)
        # A sample held over a step has variance intensity / h.
        p["sensor_noise_m2_s"] = (sensor_noise * BEARING_STD_M) ** 2 * STEP_S
    return p


def toml_table(d):
    return "{ " + ", ".join(f"{k} = {v!r}" for k, v in d.items()) + " }"


def campaign(k, plant, xis=None):
    lines = ["[defaults]", "fmi_version = 2", "step_s = 1e-4", 'format = "csv"', "decimation = 4",
             'record = ["bearing_*", "current_*", "d*_y", "d*_z", "controller.injected_*"]',
             f"excitation = {EXCITATION}", f"plant = {toml_table(plant)}", ""]
    cases = [("base-1", 100 * k + 1, {}), ("base-2", 100 * k + 2, {}), ("healthy-test", 100 * k + 3, {})]
    for xi in xis or XIS:
        for seg in (1, 2, 3):
            for pos in (1, 2, 3):
                cases.append((f"s{seg}-{POSITIONS[pos]}-xi{xi}", 100 * k + 3,
                              {"fault_segment": seg, "fault_position": pos, "fault_xi_s": xi,
                               "fault_xi_b": xi, "fault_length_m": 0.02}))
    for name, seed, fault in cases:
        lines += ["[[scenario]]", f'name = "{name}"', f"seed = {seed}"]
        if fault:
            lines.append(f"plant = {toml_table(dict(plant, **fault))}")
        lines.append("")
    return "\n".join(lines), [c[0] for c in cases]


PASSIVE_RECORD = ('record = ["d*_y", "d*_z", "d*_vy", "d*_vz", "controller.x_y1_1", "controller.x_y1_2", '
                  '"controller.x_y1_3", "controller.x_y4_1", "controller.x_y4_2", "controller.x_y4_3", '
                  '"controller.x_z1_1", "controller.x_z1_2", "controller.x_z1_3", "controller.x_z4_1", '
                  '"controller.x_z4_2", "controller.x_z4_3"]')


def passive_campaign(k, plant, n_train):
    """The same machine and faults without a test signal, 20 s each (the FRF
    test's duration), the passive path's record (Table 3) and `n_train`
    healthy training runs of 20 s."""
    text, names = campaign(k, plant)
    text = text.replace(f"excitation = {EXCITATION}\n", "")
    text = re.sub(r'record = \[.*\]', PASSIVE_RECORD, text, count=1)
    text = text.replace('decimation = 4', 'decimation = 4\nduration_s = 20.0')
    extra = []
    for j in range(3, n_train + 1):
        extra += ["[[scenario]]", f'name = "base-{j}"', f"seed = {100 * k + 10 + j}", ""]
    return text + "\n".join(extra), names + [f"base-{j}" for j in range(3, n_train + 1)]


def run_passive(k, work, n_train, sensor_noise=0.0):
    plant = machine(k, sensor_noise)
    text, names = passive_campaign(k, plant, n_train)
    d = work / f"p{k}"
    d.mkdir(parents=True, exist_ok=True)
    (d / "c.toml").write_text(text)
    subprocess.run([str(COSIM), "run", str(d / "c.toml"), "--out", str(d / "runs")], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out = subprocess.run([str(DIAGNOSE), "report", str(d / "runs"), "--train-on-healthy", "--json"],
                         check=True, capture_output=True, text=True)
    rows = []
    for c in json.loads(out.stdout)["cases"]:
        if c["name"].startswith("base"):
            continue
        rows.append({"machine": k, "name": c["name"], "verdict_kind": c["verdict_kind"],
                     "segment": c["verdict_segment"], "position_m": c["position_m"], "xi": c["xi_estimate"]})
    return rows


def calibrated_rotor(k, work, plant):
    """The machine's rotor calibrated from six 100 s healthy runs of normal
    operation (no test signal; the passive path's record), as an engineer
    calibrates before testing: `diagnose calibrate`."""
    lines = ["[defaults]", "fmi_version = 2", "step_s = 1e-4", 'format = "csv"', "decimation = 4",
             "duration_s = 100.0", PASSIVE_RECORD, f"plant = {toml_table(plant)}", ""]
    for j in range(1, 7):
        lines += ["[[scenario]]", f'name = "healthy-{j}"', f"seed = {100 * k + 50 + j}", ""]
    d = work / f"cal{k}"
    d.mkdir(parents=True, exist_ok=True)
    (d / "c.toml").write_text("\n".join(lines))
    out = d / "calibrated.toml"
    if not out.exists():
        subprocess.run([str(COSIM), "run", str(d / "c.toml"), "--out", str(d / "runs")], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        subprocess.run([str(DIAGNOSE), "calibrate", "--healthy",
                        *[str(d / "runs" / f"healthy-{j}.csv") for j in range(1, 7)], "--out", str(out)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return out


def run_machine(k, work, reuse=False, sensor_noise=0.0, xis=None, calibrate=False):
    plant = machine(k, sensor_noise)
    text, names = campaign(k, plant, xis)
    d = work / f"m{k}"
    d.mkdir(parents=True, exist_ok=True)
    (d / "c.toml").write_text(text)
    if not reuse:
        subprocess.run([str(COSIM), "run", str(d / "c.toml"), "--out", str(d / "runs")], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    tests = [str(d / "runs" / f"{n}.csv") for n in names if not n.startswith("base")]
    rotor = ["--rotor", str(calibrated_rotor(k, work, plant))] if calibrate else []
    out = subprocess.run([str(DIAGNOSE), "frf-locate", "--json", *rotor, "--baseline",
                          str(d / "runs" / "base-1.csv"), str(d / "runs" / "base-2.csv"), "--", *tests],
                         check=True, capture_output=True, text=True)
    res = json.loads(out.stdout)["runs"]
    rows = []
    for name, r in zip([n for n in names if not n.startswith("base")], res):
        side = json.loads((d / "runs" / f"{name}.json").read_text())
        truth = side["fault"]
        fit = r["fit"]
        rows.append({"machine": k, "name": name, "true": truth, "detected": fit["detected"],
                     "suspect": fit["suspect"], "severity": fit["severity"], "delta_j": fit["delta_j"],
                     "threshold": fit["threshold"]})
    return {"machine": k, "plant": plant, "rows": rows}


def tables(d):
    rows = [r for m in d["machines"] for r in m["rows"]]
    n_m = len(d["machines"])
    healthy = [r for r in rows if r["true"] is None]
    print(f"{n_m} machines; false alarms on healthy tests: {sum(r['detected'] for r in healthy)}/{len(healthy)}")
    passive = {(p["machine"], p["name"]): p for m in d["machines"] for p in m.get("passive", [])}
    head = "| fault | xi | FRF: detected | segment right | centre within 25 mm | xi within 0.05 |"
    if passive:
        hp = [p for p in passive.values() if p["name"] == "healthy-test"]
        print(f"passive path (20 s runs, {d['machines'][0].get('passive_train')} healthy 20 s training runs): "
              f"false alarms {sum(p['verdict_kind'] is not None for p in hp)}/{len(hp)}")
        head += " passive: detected | segment | centre | xi |"
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for xi in sorted({r["true"]["xi_s"] for r in rows if r["true"]}):
        for seg in ("s1", "s2", "s3"):
            for pos in POSITIONS.values():
                rs = [r for r in rows if r["true"] and r["true"]["segment"] == seg
                      and r["true"]["position"] == pos and abs(r["true"]["xi_s"] - xi) < 1e-9]
                det = [r for r in rs if r["detected"]]
                segr = [r for r in det if r["suspect"].get("segment") == seg]
                cen = [r for r in segr if abs(r["suspect"]["centre_m"] - r["true"]["centre_m"]) <= 0.025]
                sev = [r for r in cen if abs(r["severity"] - xi) <= 0.05]
                line = (f"| {seg} {pos} | {xi} | {len(det)}/{len(rs)} | {len(segr)}/{len(rs)} | "
                        f"{len(cen)}/{len(rs)} | {len(sev)}/{len(rs)} |")
                if passive:
                    ps = [passive[(r["machine"], r["name"])] for r in rs if (r["machine"], r["name"]) in passive]
                    pdet = [p for p in ps if p["verdict_kind"] is not None]
                    pseg = [p for p in pdet if p["segment"] == seg]
                    true_c = rs[0]["true"]["centre_m"]
                    pcen = [p for p in pseg if p["position_m"] is not None and abs(p["position_m"] - true_c) <= 0.025]
                    pxi = [p for p in pcen if p["xi"] is not None and abs(p["xi"] - xi) <= 0.05]
                    line += f" {len(pdet)}/{len(ps)} | {len(pseg)}/{len(ps)} | {len(pcen)}/{len(ps)} | {len(pxi)}/{len(ps)} |"
                print(line)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--machines", type=int, default=10)
    ap.add_argument("--first", type=int, default=1,
                    help="number of the first machine (machines are drawn from their number: "
                         "--first 11 gives ten machines no earlier run has seen)")
    ap.add_argument("--work", type=Path, default=ROOT / "target" / "frf-study")
    ap.add_argument("--passive", action="store_true",
                    help="also the passive path on the same machines at the same test duration (20 s)")
    ap.add_argument("--reuse-runs", action="store_true",
                    help="diagnose the FRF runs already in --work again (after a change of diagnose only)")
    ap.add_argument("--train", type=int, default=6, help="healthy 20 s training runs of the passive path")
    ap.add_argument("--sensor-noise", type=float, default=0.0,
                    help="bearing-sensor noise, fraction of an unexcited bearing signal's std (0: none, as the model)")
    ap.add_argument("--excitation", help="another test signal (a cosim excitation table), e.g. one aimed at the bending modes")
    ap.add_argument("--xi", type=float, action="append", help="only these severities (repeatable)")
    ap.add_argument("--tag", default="", help="suffix of the data file and work folder")
    ap.add_argument("--calibrate", action="store_true",
                    help="the model bank from the machine's rotor calibrated on six 100 s healthy runs "
                         "(`diagnose calibrate`) instead of the rotor file")
    a = ap.parse_args()
    global DATA, EXCITATION
    if a.excitation:
        EXCITATION = a.excitation
    if a.sensor_noise > 0:
        DATA = DATA.with_name(f"frf_location_study_noise{a.sensor_noise:g}.json")
        a.work = a.work.with_name(a.work.name + f"-noise{a.sensor_noise:g}")
    if a.tag:
        DATA = DATA.with_name(DATA.stem + f"_{a.tag}.json")
        a.work = a.work.with_name(a.work.name + f"-{a.tag}")
    if not a.no_run:
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "cosim", "-p", "diagnose"], cwd=ROOT, check=True)
        if not a.reuse_runs:
            subprocess.run(["cargo", "xtask", "fmu"], cwd=ROOT, check=True, capture_output=True)
        old = json.loads(DATA.read_text()) if DATA.exists() else {}
        machines = old.get("machines", []) if a.passive else []
        kept = {m["machine"]: m for m in old.get("machines", [])}
        for k in range(a.first, a.first + a.machines):
            if a.passive:
                m = next(m for m in machines if m["machine"] == k)
                m["passive"] = run_passive(k, a.work, a.train, a.sensor_noise)
                m["passive_train"] = a.train
            else:
                m = run_machine(k, a.work, a.reuse_runs, a.sensor_noise, a.xi, a.calibrate)
                for key in ("passive", "passive_train"):
                    if key in kept.get(k, {}):
                        m[key] = kept[k][key]
                machines.append(m)
            DATA.parent.mkdir(parents=True, exist_ok=True)
            DATA.write_text(json.dumps({"machines": machines, "excitation": EXCITATION}, indent=1))
            print(f"machine {k} done", file=sys.stderr)
    tables(json.loads(DATA.read_text()))


if __name__ == "__main__":
    main()
