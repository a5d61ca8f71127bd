#!/usr/bin/env python3
"""Diagnosis of rotors that are not their model file, printed as the README's table.

    python3 bench/robustness_study.py                 # 20 rotors x 28 runs x 100 s (about 30 min on 2 cores)
    python3 bench/robustness_study.py --duration 60 --healthy 6 --out bench/data/robustness_study_60s.json
    python3 bench/robustness_study.py --duration 60 --healthy 6 --model-elements 5 --out bench/data/robustness_study_elements5.json
    python3 bench/robustness_study.py --no-run        # re-print bench/data/robustness_study.json
    python3 bench/robustness_study.py --rotors 5 --duration 60
    python3 bench/robustness_study.py --resume        # go on after the rotors the JSON has

Runs `cargo run --release -p diagnose --example robustness` (the model core's
sampled loop, bit-identical to the FMUs under cosim, straight into the
features). Per random rotor (every calibratable parameter within +-5 % of the
file's, a mesh of 4-6 elements per segment, speed within +-5 %): healthy
training runs, healthy test runs and shaft faults at random places (segment
uniform, start uniform in it, length 0.01-0.04 m, xi 0.6-0.8), each recorded
with white measurement noise of 0, 5 % and 20 % of each signal's std. Three
diagnoses of each test run: the paper's MSD rule (networks), the model-based
location on the rotor file, and after calibration to the training runs.

Scoring: segment right = detected and that segment; position within +-25 mm
of the damage zone's centre (the MSD rule: the centre of the paper place it
names); xi within +-0.05 of the compliance-equivalent severity at the
estimate's length (L (1/xi - 1) is what the correlations see of a short
zone). False alarms with their 95 % Clopper-Pearson interval; the severity's
error against the standard error the diagnosis reports (`xi_sd`). Standard
library only.
"""

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "bench" / "data" / "robustness_study.json"


def equivalent_xi(true_xi, true_len, est_len):
    return 1.0 / (1.0 + true_len * (1.0 / true_xi - 1.0) / est_len)


def score(rs, method):
    faults = [r for r in rs if r["group"] == "fault"]
    healthy = [r for r in rs if r["group"] == "healthy"]
    n = len(faults)
    det = seg = pos = xi = 0
    for r in faults:
        v = r[method]
        if not v["detected"]:
            continue
        det += 1
        if v["segment"] != r["true_segment"]:
            continue
        seg += 1
        if v["position_m"] is not None and abs(v["position_m"] - r["true_centre_m"]) <= 0.025:
            pos += 1
        if v.get("xi_estimate") is not None:
            eq = equivalent_xi(r["true_xi"], r["true_length_m"], v["length_m"])
            if abs(v["xi_estimate"] - eq) <= 0.05:
                xi += 1
    fa = sum(r[method]["detected"] for r in healthy)
    return n, det, seg, pos, xi, fa, len(healthy)


def binom_cdf(k, n, p):
    return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(k + 1))


def clopper_pearson(k, n, level=0.95):
    """Exact two-sided interval for a binomial proportion (bisection on the CDF)."""
    a = (1 - level) / 2

    def solve(f):
        lo, hi = 0.0, 1.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if f(mid):
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    lower = 0.0 if k == 0 else solve(lambda p: 1 - binom_cdf(k - 1, n, p) < a)
    upper = 1.0 if k == n else solve(lambda p: binom_cdf(k, n, p) > a)
    return lower, upper


def pct(k, n):
    return f"{k}/{n} ({100.0 * k / n:.0f} %)" if n else "-"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--rotors", type=int, default=20)
    ap.add_argument("--duration", type=float, default=100.0)
    ap.add_argument("--train", type=int, default=6)
    ap.add_argument("--healthy", type=int, default=12)
    ap.add_argument("--faults", type=int, default=10)
    ap.add_argument("--model-elements", type=int, default=0,
                    help="mesh the model's rotor file with N elements per segment (0: the file's; the oracle takes >= 3)")
    ap.add_argument("--out", type=Path, default=DATA)
    ap.add_argument("--resume", action="store_true",
                    help="keep the rotors --out already has (same settings) and run the rest")
    a = ap.parse_args()
    if not a.no_run:
        cmd = ["cargo", "run", "--release", "-q", "-p", "diagnose", "--example", "robustness", "--",
               "--rotors", str(a.rotors), "--duration", str(a.duration), "--train", str(a.train),
               "--healthy", str(a.healthy), "--faults", str(a.faults), "--out", str(a.out),
               "--model-elements", str(a.model_elements)]
        if a.resume:
            cmd.append("--resume")
        a.out.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run(cmd, cwd=ROOT, check=True)
    d = json.loads(a.out.read_text())
    planned = d.get("rotors_planned", d["rotors"])
    if planned != d["rotors"]:
        print(f"(cut short: {d['rotors']} of {planned} rotors)")
    if d.get("model_elements"):
        print(f"(the model's rotor file meshed with {d['model_elements']} elements per segment)")
    print(f"{d['rotors']} random rotors (+-{100 * d['spread']:.0f} %), {d['train_runs']} training, "
          f"{d['healthy_runs']} healthy test and {d['fault_runs']} fault runs each, {d['duration_s']:.0f} s per run; "
          f"wall {d['wall_s'] / 60:.0f} min\n")
    print("| noise (of signal std) | method | detected | segment right | position within 25 mm | xi within 0.05 | false alarms |")
    print("|---|---|---|---|---|---|---|")
    names = [("msd_rule", "MSD rule (paper)"), ("file", "model, rotor file"), ("calibrated", "model, calibrated")]
    for level in d["noise_levels"]:
        rs = [r for r in d["runs"] if r["noise"] == level]
        for key, label in names:
            n, det, seg, pos, xi, fa, nh = score(rs, key)
            xis = pct(xi, n) if key != "msd_rule" else "-"
            print(f"| {100 * level:.0f} % | {label} | {pct(det, n)} | {pct(seg, n)} | {pct(pos, n)} | {xis} | {pct(fa, nh)} |")
    # The calibrated column's false alarms with their uncertainty, and the
    # severity's error in units of its reported standard error.
    print()
    print("| noise | false alarms (calibrated), 95 % interval | of them by the model's test | xi error: mean, sd | reported xi_sd, median | within 1 / 2 xi_sd |")
    print("|---|---|---|---|---|---|")
    for level in d["noise_levels"]:
        rs = [r for r in d["runs"] if r["noise"] == level]
        healthy = [r for r in rs if r["group"] == "healthy"]
        k = sum(r["calibrated"]["detected"] for r in healthy)
        lo, hi = clopper_pearson(k, len(healthy))
        by_model = sum(bool(r["calibrated"].get("model_alarm")) for r in healthy)
        errs, zs, sds = [], [], []
        for r in rs:
            v = r["calibrated"]
            if r["group"] != "fault" or not v["detected"] or v["segment"] != r["true_segment"]:
                continue
            e = v["xi_estimate"] - equivalent_xi(r["true_xi"], r["true_length_m"], v["length_m"])
            errs.append(e)
            if v.get("xi_sd"):
                zs.append(e / v["xi_sd"])
                sds.append(v["xi_sd"])
        mean = sum(errs) / len(errs)
        sd = math.sqrt(sum((e - mean) ** 2 for e in errs) / (len(errs) - 1))
        if sds:
            sds.sort()
            within = (f"{sum(abs(z) < 1 for z in zs)}/{len(zs)}, {sum(abs(z) < 2 for z in zs)}/{len(zs)}")
            med = f"{sds[len(sds) // 2]:.3f}"
        else:
            within, med = "-", "-"
        print(f"| {100 * level:.0f} % | {pct(k, len(healthy))}, {100 * lo:.1f}-{100 * hi:.1f} % | {by_model} | "
              f"{mean:+.3f}, {sd:.3f} | {med} | {within} |")
    cal = d["calibrations"]
    print()
    print("| noise | calibration wall [s] median | misfit / expectation median | converged | warnings |")
    print("|---|---|---|---|---|")
    for level in d["noise_levels"]:
        cs = [c for c in cal if c["noise"] == level]
        secs = sorted(c["seconds"] for c in cs)
        ratio = sorted(c["misfit"] / c["dof"] for c in cs if c["dof"] > 0)
        conv = sum(c["converged"] for c in cs)
        warn = sum(bool(c["warnings"]) for c in cs)
        print(f"| {100 * level:.0f} % | {secs[len(secs) // 2]:.1f} | {ratio[len(ratio) // 2]:.2f} | "
              f"{conv}/{len(cs)} | {warn}/{len(cs)} |")
    # Parameter errors: file vs calibrated, identified knobs, noise-free runs.
    print()
    print("| parameter | identified | plant vs file, median abs error | calibrated, median abs error |")
    print("|---|---|---|---|")
    fields = {}
    for c in cal:
        if c["noise"] != d["noise_levels"][0]:
            continue
        for e in c["estimates"]:
            fields.setdefault(e["field"], []).append(e)
    for f, es in fields.items():
        ident = sum(e["identified"] for e in es)
        ef = sorted(abs(e["error_file"]) for e in es)
        ec = sorted(abs(e["error_calibrated"]) for e in es)
        print(f"| {f} | {ident}/{len(es)} | {100 * ef[len(ef) // 2]:.1f} % | {100 * ec[len(ec) // 2]:.1f} % |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
