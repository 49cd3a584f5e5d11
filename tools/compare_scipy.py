#!/usr/bin/python3
"""Solve the TOA problems exported by ceres_compare_bench with scipy.optimize.least_squares.

    build-bench/bin/ceres_compare_bench --export=DIR ...      # writes DIR/toa_<n>.json
    /usr/bin/python3 tools/compare_scipy.py DIR [--bench-json DIR/bench.json] [--out DIR/scipy.json]

Same problems, model, start point and stopping rule as ours (see bench/ceres_compare_bench.cpp):
residual r_i = (range_i - |p - a_i|) / sigma_i with the analytic Jacobian, x0 = our initial_guess,
x_scale = 1 (metres). 'trf' stops when |dx| < xtol (xtol + |x|), the form of Ceres' parameter tolerance,
with xtol set per fix so that the bound equals our absolute step tolerance at x0 (ftol, gtol disabled).
'lm' (MINPACK lmder) stops when the trust-region radius Delta <= xtol |x| (Delta is about 2|step| near
convergence), with the same xtol; ftol = gtol = 1e-15 (MINPACK needs them above machine epsilon).

Timing: time.perf_counter (wall) and time.process_time (CPU) around a loop over the whole batch, per
fix = total / count, minimum over --repeats passes (the least disturbed pass on a shared machine).
With --bench-json (Google Benchmark JSON of ceres_compare_bench) prints one markdown table of per-fix
times and ratios of ours vs Ceres vs scipy.
"""

import argparse
import glob
import json
import math
import os
import sys
import time

import numpy as np
import scipy
from scipy.optimize import least_squares


def load(path):
    with open(path) as f:
        d = json.load(f)
    problems = []
    for p in d["problems"]:
        problems.append({
            "a": np.array(p["a"], dtype=float),
            "range": np.array(p["range"], dtype=float),
            "w": 1.0 / np.array(p["sigma"], dtype=float),
            "p0": np.array(p["p0"], dtype=float),
            "ours": np.array(p["ours"], dtype=float),
        })
    return d, problems


def fun(x, a, rng, w):
    return (rng - np.sqrt(((x - a) ** 2).sum(axis=1))) * w


def jac(x, a, rng, w):
    d = x - a
    r = np.sqrt((d * d).sum(axis=1))
    return d * (-w / r)[:, None]


def xtol_for(x0, tol):
    """Relative xtol whose bound xtol (xtol + |x0|) equals the absolute step tolerance tol."""
    n = float(np.linalg.norm(x0))
    return 0.5 * (math.sqrt(n * n + 4.0 * tol) - n)


def solve_one(p, method, tol):
    xt = xtol_for(p["p0"], tol)
    if method == "lm":
        return least_squares(fun, p["p0"], jac=jac, method="lm", x_scale=1.0, xtol=xt, ftol=1e-15, gtol=1e-15,
                             args=(p["a"], p["range"], p["w"]))
    return least_squares(fun, p["p0"], jac=jac, method="trf", x_scale=1.0, xtol=xt, ftol=None, gtol=None,
                         args=(p["a"], p["range"], p["w"]))


def run(problems, method, tol, repeats):
    results = [solve_one(p, method, tol) for p in problems]  # untimed pass: agreement and counts
    max_dp = max(float(np.linalg.norm(r.x - p["ours"])) for r, p in zip(results, problems))
    wall, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        for p in problems:
            solve_one(p, method, tol)
        t1, c1 = time.perf_counter(), time.process_time()
        wall.append((t1 - t0) / len(problems))
        cpu.append((c1 - c0) / len(problems))
    return {
        "method": method,
        "us_per_fix": min(wall) * 1e6,
        "cpu_us_per_fix": min(cpu) * 1e6,
        "max_dp_m": max_dp,
        "mean_nfev": float(np.mean([r.nfev for r in results])),
        "failures": sum(1 for r in results if r.status <= 0),
        "count": len(problems),
    }


def bench_times(path):
    """Per benchmark name: min CPU and min real time (µs) over the repetitions, and its counters."""
    with open(path) as f:
        d = json.load(f)
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}
    out = {}
    for b in d["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue
        name = b.get("run_name", b["name"])
        cpu = b["cpu_time"] * scale[b["time_unit"]]
        wall = b["real_time"] * scale[b["time_unit"]]
        e = out.setdefault(name, {"cpu": cpu, "wall": wall})
        e["cpu"], e["wall"] = min(e["cpu"], cpu), min(e["wall"], wall)
        for k in ("max_dp_m", "iters", "allocs_per_fix", "nonconv"):
            if k in b:
                e[k] = b[k]
    return out


LABELS = [
    ("ours/gn_given_start", "**ours GN** (from the same start)"),
    ("ours/gn_full", "ours GN incl. its initial_guess (engine path)"),
    ("ours/initial_guess", "(ours initial_guess alone: closed-form ls start)"),
    ("ceres/dense_qr/analytic/build", "Ceres LM DENSE_QR, analytic, new Problem"),
    ("ceres/dense_qr/autodiff/build", "Ceres LM DENSE_QR, autodiff, new Problem"),
    ("ceres/dense_normal_cholesky/analytic/build", "Ceres LM DENSE_NORMAL_CHOLESKY, analytic, new Problem"),
    ("ceres/dense_normal_cholesky/autodiff/build", "Ceres LM DENSE_NORMAL_CHOLESKY, autodiff, new Problem"),
    ("ceres/dense_qr/analytic/reused", "Ceres LM DENSE_QR, analytic, reused Problem"),
    ("ceres/dense_normal_cholesky/analytic/reused", "Ceres LM DENSE_NORMAL_CHOLESKY, analytic, reused Problem"),
]


def best(bench, n, suffix, field):
    v = [bench[f"{k}/{n}"][field] for k, _ in LABELS if k.endswith(suffix) and f"{k}/{n}" in bench]
    return min(v) if v else float("nan")


def print_tables(bench, scipy_results):
    sizes = sorted(scipy_results)
    print("\nPer-fix time, TOA, identical problems / model / start / stopping rule; min over repetitions.\n"
          "Ratios = their time / ours GN from the same start (CPU time; wall-clock ratio in brackets).\n")
    print("| anchors | solver | CPU µs/fix | wall µs/fix | × ours GN | iterations | max ‖Δp‖ vs ours [m] | allocs/fix |")
    print("|---:|---|---:|---:|---:|---:|---:|---:|")
    summary = []
    for n in sizes:
        ours = bench.get(f"ours/gn_given_start/{n}")
        if ours is None:
            continue
        rows = []
        for key, label in LABELS:
            b = bench.get(f"{key}/{n}")
            if b is not None:
                it = f"{b['iters']:.2f}" if "iters" in b else "-"
                al = f"{b['allocs_per_fix']:.0f}" if "allocs_per_fix" in b else "-"
                rows.append((label, b["cpu"], b["wall"], it, b.get("max_dp_m"), al))
        for r in scipy_results[n]:
            rows.append((f"scipy least_squares '{r['method']}'", r["cpu_us_per_fix"], r["us_per_fix"],
                         f"{r['mean_nfev']:.2f} nfev", r["max_dp_m"], "-"))
        for label, cpu, wall, it, dp, al in rows:
            dps = "-" if dp is None else f"{dp:.1e}"
            print(f"| {n} | {label} | {cpu:.2f} | {wall:.2f} | {cpu / ours['cpu']:.1f} ({wall / ours['wall']:.1f}) | "
                  f"{it} | {dps} | {al} |")
        sp = {r["method"]: r for r in scipy_results[n]}
        ratio = lambda t, field: t / ours[field]
        summary.append((n, ours, {
            "ceres_build": (best(bench, n, "/build", "cpu"), best(bench, n, "/build", "wall")),
            "ceres_reused": (best(bench, n, "/reused", "cpu"), best(bench, n, "/reused", "wall")),
            "lm": (sp["lm"]["cpu_us_per_fix"], sp["lm"]["us_per_fix"]),
            "trf": (sp["trf"]["cpu_us_per_fix"], sp["trf"]["us_per_fix"]),
        }))
    print("\nSummary, GN per fix: ratio of their CPU time to ours (wall-clock ratio in brackets)\n")
    print("| anchors | ours GN CPU µs | Ceres, best new-Problem setup | Ceres, best reused-Problem setup "
          "| scipy 'lm' | scipy 'trf' |")
    print("|---:|---:|---:|---:|---:|---:|")
    for n, ours, t in summary:
        cell = lambda k: f"{t[k][0] / ours['cpu']:.0f}× ({t[k][1] / ours['wall']:.0f}×)"
        print(f"| {n} | {ours['cpu']:.2f} | {cell('ceres_build')} | {cell('ceres_reused')} | {cell('lm')} | "
              f"{cell('trf')} |")
    for n, ours, t in summary:
        if n != 8:
            continue
        ceres = min(t["ceres_build"][0], t["ceres_reused"][0]) / ours["cpu"]
        sp = min(t["lm"][0], t["trf"][0]) / ours["cpu"]
        print(f"\nTargets, GN with 8 anchors (CPU time, against the fastest setup of each): "
              f"≥ 20× Ceres: {ceres:.1f}× -> {'met' if ceres >= 20 else 'MISSED'}; "
              f"≥ 500× scipy: {sp:.0f}× -> {'met' if sp >= 500 else 'MISSED'}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="directory with toa_<n>.json from ceres_compare_bench --export=DIR")
    ap.add_argument("--repeats", type=int, default=3, help="timed passes per batch (minimum is reported)")
    ap.add_argument("--limit", type=int, default=0, help="use only the first N problems of each batch")
    ap.add_argument("--bench-json", help="Google Benchmark JSON of ceres_compare_bench: print the combined table")
    ap.add_argument("--out", help="write the scipy results as JSON here")
    ap.add_argument("--scipy-json", help="do not solve: take the scipy results written by an earlier --out")
    args = ap.parse_args()
    if args.scipy_json:
        with open(args.scipy_json) as f:
            results = {int(k): v for k, v in json.load(f).items()}
        if args.bench_json:
            print_tables(bench_times(args.bench_json), results)
        return

    files = sorted(glob.glob(os.path.join(args.dir, "toa_*.json")),
                   key=lambda s: int(os.path.basename(s)[4:-5]))
    if not files:
        sys.exit(f"no toa_<n>.json in {args.dir}")
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, python {sys.version.split()[0]}")
    results = {}
    for path in files:
        d, problems = load(path)
        if args.limit > 0:
            problems = problems[:args.limit]
        n = d["anchors"]
        results[n] = [run(problems, m, d["tolerance"], args.repeats) for m in ("lm", "trf")]
        for r in results[n]:
            print(f"anchors {n:2d} scipy {r['method']:3s}: {r['us_per_fix']:8.1f} us/fix (cpu {r['cpu_us_per_fix']:.1f}),"
                  f" nfev {r['mean_nfev']:.2f}, max|dp| vs ours {r['max_dp_m']:.2e} m, failures {r['failures']}"
                  f" of {r['count']}")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({str(k): v for k, v in results.items()}, f, indent=1)
    if args.bench_json:
        print_tables(bench_times(args.bench_json), results)


if __name__ == "__main__":
    main()
