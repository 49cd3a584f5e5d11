#!/usr/bin/env python3
"""NLOS mitigation in simulation (docs/nlos.md, "Mitigation in simulation"), with the CLI only:
train a channel model and a range-error model on the receive diagnostics of some seeds (and
scenarios), then solve and track
other seeds with each mitigation and score them against the truth.

  /usr/bin/python3 tools/nlos_study.py [--rtls build/bin/rtls] [--scenario scenarios/nlos-hall.yaml]
      [--train-seeds 101,102] [--train-scenarios S1,S2] [--test-seeds 1,2,3] [--kind xgb] [--keep DIR]

Prints one row per (estimator, mitigation): the 3-D RMSE and p95 error (m) averaged over the test
seeds, and the share of fixes flagged nlos. The scored seeds are never seen in training."""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

FEATURES = "fp_ampl1,fp_ampl2,fp_ampl3,cir_power,std_noise,rxpacc,fp_level,rx_level,power_diff"
RUNS = [("gn", "none"), ("gn", "weight"), ("gn", "exclude"), ("gn", "correct"), ("robust", "none"),
        ("robust", "weight"), ("ekf", "none"), ("ekf", "weight"), ("ekf", "scale"), ("ekf", "correct")]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r


def simulate(rtls, scenario, seed, out):
    run([rtls, "simulate", "--scenario", scenario, "--seed", str(seed), "--out", out, "--quiet"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rtls", default="build/bin/rtls")
    ap.add_argument("--scenario", default="scenarios/nlos-hall.yaml")
    ap.add_argument("--train-scenarios", default="", help="default: the scored scenario")
    ap.add_argument("--train-seeds", default="101,102")
    ap.add_argument("--test-seeds", default="1,2,3")
    ap.add_argument("--kind", default="xgb")
    ap.add_argument("--keep", default="", help="keep the simulated files in this folder")
    a = ap.parse_args()
    work = a.keep or tempfile.mkdtemp(prefix="nlos-study-")
    os.makedirs(work, exist_ok=True)
    try:
        train_rows, header = [], None
        for scenario in (a.train_scenarios or a.scenario).split(","):
            for seed in a.train_seeds.split(","):
                d = os.path.join(work, f"train-{os.path.basename(scenario)}-{seed}")
                simulate(a.rtls, scenario, seed, d)
                with open(os.path.join(d, "diagnostics.csv")) as f:
                    lines = f.read().splitlines()
                header = header or lines[0]
                train_rows += lines[1:]
        table = os.path.join(work, "train.csv")
        with open(table, "w") as f:
            f.write("\n".join([header] + train_rows) + "\n")
        model = os.path.join(work, "model.json")
        run([a.rtls, "nlos", "train", "--data", table, "--model", a.kind, "--classes", "2", "--features",
             FEATURES, "--out", model, "--quiet"])
        bias = os.path.join(work, "bias.json")
        run([a.rtls, "nlos", "train", "--data", table, "--target", "error", "--features", FEATURES, "--out", bias,
             "--quiet"])
        score = run([a.rtls, "nlos", "eval", "--data", table, "--model", model, "--json"])
        print(f"model: {a.kind}, {len(train_rows)} training links; on its training data "
              f"accuracy {json.loads(score.stdout)['accuracy']:.4f}")
        totals = {r: [0.0, 0.0, 0.0] for r in RUNS}
        seeds = a.test_seeds.split(",")
        for seed in seeds:
            d = os.path.join(work, f"test-{seed}")
            simulate(a.rtls, a.scenario, seed, d)
            held = run([a.rtls, "nlos", "eval", "--data", os.path.join(d, "diagnostics.csv"), "--model", model,
                        "--json"])
            spread = json.loads(run([a.rtls, "nlos", "eval", "--data", os.path.join(d, "diagnostics.csv"), "--model",
                                     bias, "--json"]).stdout)
            print(f"seed {seed}: classifier accuracy {json.loads(held.stdout)['accuracy']:.4f} on its links; range "
                  f"error RMSE {spread['before']['rmse']:.3f} m, after correction {spread['after']['rmse']:.3f} m")
            for method, mitigation in RUNS:
                fixes = os.path.join(d, f"{method}-{mitigation}.csv")
                measurements = os.path.join(d, "ranges.csv")
                if not os.path.exists(measurements):
                    measurements = os.path.join(d, "tdoa.csv")
                common = ["--anchors", os.path.join(d, "anchors.csv"), "--input", measurements, "--out", fixes]
                if mitigation != "none":
                    common += ["--nlos-model", model, "--diagnostics", os.path.join(d, "diagnostics.csv"),
                               "--mitigation", mitigation, "--bias-model", bias]
                cmd = [a.rtls, "track", "--filter", "ekf"] if method == "ekf" else [a.rtls, "solve", "--method",
                                                                                    method]
                run(cmd + common)
                e = json.loads(run([a.rtls, "eval", "--estimate", fixes, "--truth", os.path.join(d, "truth.csv"),
                                    "--json"]).stdout)
                with open(fixes) as f:
                    lines = f.read().splitlines()
                column = lines[0].split(",").index("flags")
                rows = [r.split(",") for r in lines[1:]]
                flagged = sum("nlos" in r[column].split("|") for r in rows) / max(len(rows), 1)
                t = totals[(method, mitigation)]
                t[0] += e["rmse_3d"] / len(seeds)
                t[1] += e["p95_3d"] / len(seeds)
                t[2] += flagged / len(seeds)
        print(f"\n{'estimator':10s} {'mitigation':10s} {'RMSE 3-D (m)':>13s} {'p95 3-D (m)':>12s} {'nlos flagged':>13s}")
        for (method, mitigation), (rmse, p95, flagged) in totals.items():
            print(f"{method:10s} {mitigation:10s} {rmse:13.3f} {p95:12.3f} {flagged:13.1%}")
    finally:
        if not a.keep:
            shutil.rmtree(work)


if __name__ == "__main__":
    main()
