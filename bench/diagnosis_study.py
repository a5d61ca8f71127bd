#!/usr/bin/env python3
"""Diagnosis rates over noise seeds (issue 5), printed as the README's tables.

    python3 bench/diagnosis_study.py                 # 20 seeds x 60 s: ~15 min on 2 cores
    python3 bench/diagnosis_study.py --no-run        # re-print bench/data/diagnosis_study.json
    python3 bench/diagnosis_study.py --seeds 5 --duration 100 --sweep-seeds 10

Runs `cargo run --release -p diagnose --example study` (the model core's
sampled loop, bit-identical to the FMUs under cosim, straight into the
features): 12 healthy training runs (four on each of the paper's three meshes),
then per seed a healthy test run on each mesh, the nine paper faults (xi =
0.7, L_d = 0.02 m), four AMB axis faults (10 % actuator loss on y1 and z4,
5 % probe gain drift on y4 and z1), and a severity sweep (xi = 0.99..0.9) at
s1 near d1 (a bearing), s2 centre and s3 centre. The model-based location is
calibrated to the training runs first, as `diagnose report --train-on-healthy`
does.
Standard library only.
"""

import argparse
import collections
import json
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "bench" / "data" / "diagnosis_study.json"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--sweep-seeds", type=int, default=3)
    ap.add_argument("--duration", type=float, default=60.0)
    a = ap.parse_args()
    if not a.no_run:
        cmd = ["cargo", "run", "--release", "-q", "-p", "diagnose", "--example", "study", "--",
               "--seeds", str(a.seeds), "--sweep-seeds", str(a.sweep_seeds), "--duration", str(a.duration)]
        out = subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.PIPE).stdout
        DATA.parent.mkdir(parents=True, exist_ok=True)
        DATA.write_bytes(out)
    d = json.loads(DATA.read_text())
    groups = collections.OrderedDict()
    for r in d["runs"]:
        if r["true_segment"] is None:
            key = f"healthy, mesh {r['mesh']}" if "mesh" in r else "healthy"
        else:
            key = f"s{r['true_segment']} {r['true_position']}"
            if r["group"] == "sweep":
                key += f" xi={r['true_xi']}"
        groups.setdefault((r["group"], key), []).append(r)
    print(f"{d['seeds']} seeds x {d['duration_s']:.0f} s (sweep: {d['sweep_seeds']} seeds), "
          f"{d['train_runs']} healthy training runs, kappa {d['kappa']:.2f}, wall {d['wall_s']:.0f} s\n")
    cal = d.get("calibration")
    if cal:
        print(f"calibration: misfit {cal['misfit_nominal']:.0f} -> {cal['misfit']:.0f} "
              f"(expected {cal['dof']:.0f}, z = {cal['z']:.1f}), {len(cal['warnings'])} warning(s)\n")
    print("| case | runs | detected | segment right | position right | centre error [mm] mean (max) | xi estimate (right segment) | MSD rule: segment right |")
    print("|---|---|---|---|---|---|---|---|")
    for (grp, key), rs in groups.items():
        if grp == "bearing":
            continue
        n = len(rs)
        det = sum(r["detected"] for r in rs)
        if key.startswith("healthy"):
            print(f"| {key} | {n} | false alarms {det}/{n} | | | | | |")
            continue
        seg = [r for r in rs if r["detected"] and r["segment"] == r["true_segment"]]
        pos = sum(r["position"] == r["true_position"] for r in seg)
        rule = sum(r["detected"] and r["msd_rule_segment"] == r["true_segment"] for r in rs)
        xs = [r["xi_estimate"] for r in seg if r["xi_estimate"] is not None]
        xi = f"{statistics.mean(xs):.3f} +- {statistics.pstdev(xs):.3f}" if xs else "-"
        errs = [1e3 * abs(r["position_m"] - r["true_centre_m"]) for r in seg if r.get("position_m") is not None]
        err = f"{statistics.mean(errs):.1f} ({max(errs):.1f})" if errs else "-"
        print(f"| {key} | {n} | {det}/{n} | {len(seg)}/{n} | {pos}/{n} | {err} | {xi} | {rule}/{n} |")

    # Shaft vs bearing: what the verdict names, by what is broken.
    print()
    print("| true condition | runs | verdict healthy | verdict shaft | verdict bearing | bearing: right axis and part |")
    print("|---|---|---|---|---|---|")
    rows = collections.OrderedDict()
    for r in d["runs"]:
        if r["group"] == "sweep":
            continue
        if r.get("true_kind") == "bearing":
            what = "actuator" if "actuator" in r["name"] else "probe"
            key = f"bearing {r['true_axis']} {what}"
        elif r.get("true_kind") == "shaft":
            key = "shaft (nine paper faults)"
        else:
            key = "healthy"
        rows.setdefault(key, []).append(r)
    for key, rs in rows.items():
        n = len(rs)
        h = sum(not r["detected"] for r in rs)
        sh = sum(r["detected"] and r.get("kind") == "shaft" for r in rs)
        be = sum(r["detected"] and r.get("kind") == "bearing" for r in rs)
        right = "-"
        if key.startswith("bearing"):
            part = key.split()[2]
            ok = sum(r["detected"] and r.get("kind") == "bearing" and r.get("axis") == r["true_axis"]
                     and r.get("component") == part for r in rs)
            right = f"{ok}/{n}"
        print(f"| {key} | {n} | {h}/{n} | {sh}/{n} | {be}/{n} | {right} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
