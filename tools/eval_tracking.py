#!/usr/bin/env python3
"""Real-data evaluation of `rtls track` (docs/tracking.md): runs rtls solve / rtls track / rtls eval on
the Bielefeld TWR logs and the UTIL TDOA flights and prints the markdown tables of the tracking doc.

Usage: tools/eval_tracking.py [--rtls build/bin/rtls] [--data ../shared/data] [--only bielefeld|util]
Standard library only. Every figure is a time-matched `rtls eval` without any fit; `--align` figures
(best rigid fit, which flatters) are printed beside where asked for.
"""
import argparse, csv, json, math, os, subprocess, sys, tempfile

TMP = tempfile.mkdtemp(prefix="rtls-track-eval-")


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r


def evaluate(rtls, est, truth, dims, align=False, lever=None):
    cmd = [rtls, "eval", "--estimate", est, "--truth", truth, "--dims", str(dims), "--json"]
    if lever:
        cmd += ["--lever", lever]
    if align:
        cmd.append("--align")
    return json.loads(run(cmd).stdout)


def read_xy(path, xcol="x", ycol="y"):
    with open(path) as f:
        return [(float(r["t"]), float(r[xcol]), float(r[ycol])) for r in csv.DictReader(f)]


def write_track(path, rows):
    with open(path, "w") as f:
        f.write("t,x,y,z\n")
        for t, x, y in rows:
            f.write(f"{t},{x},{y},nan\n")


def seg_dist(px, py, ax, ay, bx, by):
    dx, dy = bx - ax, by - ay
    L = dx * dx + dy * dy
    u = 0.0 if L == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / L))
    return math.hypot(px - ax - u * dx, py - ay - u * dy)


def path_distance(points, segments):
    d = sorted(min(seg_dist(x, y, *s) for s in segments) for _, x, y in points)
    if not d:
        return float("nan"), float("nan"), float("nan")
    rms = math.sqrt(sum(v * v for v in d) / len(d))
    return rms, d[len(d) // 2], d[min(len(d) - 1, int(0.95 * len(d)))]


PIPELINES = [  # label, command kind, one-shot method
    ("trilateration", "solve", "trilateration"),
    ("multilateration (ls)", "solve", "ls"),
    ("Taylor series (gn)", "solve", "gn"),
]


def our_runs(rtls, anchors, ranges, dims_args, name):
    """Yields (label, fixes path) for every pipeline on one log."""
    for label, _, m in PIPELINES:
        out = f"{TMP}/{name}_{m}.csv"
        run([rtls, "solve", "--anchors", anchors, "--input", ranges, "--method", m, *dims_args, "--out", out])
        yield label, out
        for model in ("cv", "ca"):
            out = f"{TMP}/{name}_{m}_kf_{model}.csv"
            run([rtls, "track", "--anchors", anchors, "--input", ranges, "--filter", "kf", "--pre", m,
                 "--model", model, *dims_args, "--out", out])
            yield f"{label} + KF {model.upper()}", out
    for flt in ("ekf", "ukf"):
        for model in ("cv", "ca"):
            out = f"{TMP}/{name}_{flt}_{model}.csv"
            run([rtls, "track", "--anchors", anchors, "--input", ranges, "--filter", flt, "--model", model,
                 *dims_args, "--out", out])
            yield f"{flt.upper()} {model.upper()}", out


AUTHOR = [("tri_kf", "author: trilateration + KF"), ("ml_kf", "author: multilateration + KF"),
          ("ts_kf", "author: Taylor series + KF"), ("ekf", "author: EKF"), ("ukf", "author: UKF")]


def author_tracks(path, name):
    for col, label in AUTHOR:
        out = f"{TMP}/{name}_author_{col}.csv"
        write_track(out, read_xy(path, col + "_x", col + "_y"))
        yield label, out


def lab(rtls, data):
    lab = f"{data}/bielefeld-twr/lab"
    with open(f"{lab}/vicon_to_anchor_frame.csv") as f:
        tr = next(csv.DictReader(f))
    yaw, tx, ty = math.radians(float(tr["yaw_deg"])), float(tr["tx"]), float(tr["ty"])
    print("### Bielefeld lab: 2-D RMSE against Vicon, time-matched, no fit (aligned = after a best rigid fit)\n")
    print("Ours: anchors `lab/anchors_vicon_fit.csv`, `--dims 2 --height 0.57`, Vicon frame. Author: documented")
    print("anchor frame, Vicon mapped with `lab/vicon_to_anchor_frame.csv`.\n")
    results = {}
    for name in ("m2r", "4vnm"):
        truth = f"{lab}/{name}.vicon.csv"
        mapped = f"{TMP}/{name}_vicon_anchor_frame.csv"
        with open(truth) as f, open(mapped, "w") as g:
            g.write("t,x,y,z\n")
            for r in csv.DictReader(f):
                x, y = float(r["x"]), float(r["y"])
                g.write(f"{r['t']},{math.cos(yaw)*x - math.sin(yaw)*y + tx},"
                        f"{math.sin(yaw)*x + math.cos(yaw)*y + ty},{r['z']}\n")
        rows = []
        for label, est in our_runs(rtls, f"{lab}/anchors_vicon_fit.csv", f"{lab}/{name}.ranges.csv",
                                   ["--dims", "2", "--height", "0.57"], name):
            j = evaluate(rtls, est, truth, 2, align=True)
            rows.append((label, j["n"], j["rmse_2d"], j["aligned"]["rmse_2d"]))
        for label, est in author_tracks(f"{lab}/{name}.author_estimates.csv", name):
            j = evaluate(rtls, est, mapped, 2, align=True)
            rows.append((label, j["n"], j["rmse_2d"], j["aligned"]["rmse_2d"]))
        results[name] = rows
    print("| pipeline | m2r n | m2r RMSE (m) | m2r aligned | 4vnm n | 4vnm RMSE (m) | 4vnm aligned |")
    print("|---|---|---|---|---|---|---|")
    for a, b in zip(results["m2r"], results["4vnm"]):
        print(f"| {a[0]} | {a[1]} | {a[2]:.3f} | {a[3]:.3f} | {b[1]} | {b[2]:.3f} | {b[3]:.3f} |")
    same_frame(rtls, lab)
    bias_floor(rtls, lab)
    for name in ("m2r", "4vnm"):
        ours = min(r[2] for r in results[name] if not r[0].startswith("author"))
        best_label = min((r for r in results[name] if not r[0].startswith("author")), key=lambda r: r[2])[0]
        auth = min(r[2] for r in results[name] if r[0].startswith("author"))
        print(f"\n{name}: best of ours {ours:.3f} m ({best_label}), best of the author's five {auth:.3f} m, "
              f"ratio {ours/auth:.2f} (target <= 0.8)")
    print()


def same_frame(rtls, lab):
    """Our solvers in the author's own setting: documented anchors, Vicon mapped into that frame. The
    last row reproduces the author's 2-D model, which ignores the 2.2 m anchor-to-tag height (anchors
    put at the tag's height): it explains why the author's 4vnm figure is lower than any 3-D-correct one."""
    flat = f"{TMP}/anchors_documented_flat.csv"
    with open(f"{lab}/anchors.csv") as f, open(flat, "w") as g:
        g.write("id,x,y,z\n")
        for r in csv.DictReader(f):
            g.write(f"{r['id']},{r['x']},{r['y']},0.57\n")
    rows = [("GN, documented anchors (z 2.7994)", "solve", f"{lab}/anchors.csv"),
            ("EKF CV, documented anchors (z 2.7994)", "track", f"{lab}/anchors.csv"),
            ("GN, documented anchors, height ignored (the author's model)", "solve", flat)]
    print("\nSame frame as the author (documented anchors, Vicon mapped), time-matched 2-D RMSE:\n")
    print("| pipeline | m2r RMSE (m) | 4vnm RMSE (m) |")
    print("|---|---|---|")
    for label, kind, anchors in rows:
        cells = []
        for name in ("m2r", "4vnm"):
            out = f"{TMP}/{name}_same_frame_{len(cells)}_{kind}.csv"
            args = ["--method", "gn"] if kind == "solve" else ["--filter", "ekf", "--model", "cv"]
            run([rtls, kind, "--anchors", anchors, "--input", f"{lab}/{name}.ranges.csv", *args,
                 "--dims", "2", "--height", "0.57", "--out", out])
            cells.append(evaluate(rtls, out, f"{TMP}/{name}_vicon_anchor_frame.csv", 2)["rmse_2d"])
        print(f"| {label} | {cells[0]:.3f} | {cells[1]:.3f} |")


def bias_floor(rtls, lab):
    """The 4vnm error any unbiased estimator converges to: noise-free ranges from the Vicon median
    position plus the log's per-anchor median offsets (range_residuals.csv), solved once."""
    with open(f"{lab}/anchors_vicon_fit.csv") as f:
        anchors = [(float(r["x"]), float(r["y"]), float(r["z"])) for r in csv.DictReader(f)]
    with open(f"{lab}/range_residuals.csv") as f:
        off = {int(r["anchor"]): float(r["median_m"]) for r in csv.DictReader(f) if r["name"] == "4vnm"}
    with open(f"{lab}/4vnm.vicon.csv") as f:
        rows = list(csv.DictReader(f))
    p = [sorted(float(r[k]) for r in rows)[len(rows) // 2] for k in "xyz"]
    ranges, fix = f"{TMP}/4vnm_bias_only.csv", f"{TMP}/4vnm_bias_only_fix.csv"
    with open(ranges, "w") as g:
        g.write("t,tag,d0,d1,d2,d3\n0,0," + ",".join(f"{math.dist(p, a) + off[k]:.5f}"
                                                   for k, a in enumerate(anchors)) + "\n")
    run([rtls, "solve", "--anchors", f"{lab}/anchors_vicon_fit.csv", "--input", ranges, "--method", "gn",
         "--dims", "2", "--height", f"{p[2]}", "--out", fix])
    with open(fix) as f:
        r = next(csv.DictReader(f))
    err = math.hypot(float(r["x"]) - p[0], float(r["y"]) - p[1])
    print(f"\n4vnm bias floor: noise-free ranges with the log's per-anchor offsets give a fix {err:.3f} m "
          "from the Vicon position (every filter above converges there).")


def hall(rtls, data):
    base = f"{data}/bielefeld-twr"
    with open(f"{base}/hall-20x40/court_rectangle.csv") as f:
        pts = [(float(r["x"]), float(r["y"])) for r in csv.DictReader(f)]
    court = [(*pts[i], *pts[(i + 1) % len(pts)]) for i in range(len(pts))]
    # op8's path (square border, then an X through the corners) has no published coordinates; the
    # anchor square and its diagonals are an assumption, so these figures are indicative only.
    sq = [(0, 0, 20, 0), (20, 0, 20, 20), (20, 20, 0, 20), (0, 20, 0, 0), (0, 0, 20, 20), (20, 0, 0, 20)]
    print("### Sports hall: distance to the reference path (m), RMS / median / p95\n")
    print("op10 (LOS): basketball-court border `court_rectangle.csv`. op8 (body-blocking NLOS): distance to the")
    print("anchor square's border and diagonals (an assumed path; no coordinates are published). Ours in 2-D at")
    print("`--height 1.8` (op10, tag on the head) and `--height 1.3` (op8, chest).\n")
    res = {}
    for name, folder, h, segs in (("op10", "hall-20x40", "1.8", court), ("op8", "hall-20x20", "1.3", sq)):
        rows = []
        for label, est in our_runs(rtls, f"{base}/{folder}/anchors.csv", f"{base}/{folder}/{name}.ranges.csv",
                                   ["--dims", "2", "--height", h], name):
            rows.append((label, *path_distance(read_xy(est), segs)))
        for label, est in author_tracks(f"{base}/{folder}/{name}.author_estimates.csv", name):
            rows.append((label, *path_distance(read_xy(est), segs)))
        res[name] = rows
    print("| pipeline | op10 RMS | op10 median | op10 p95 | op8 RMS | op8 median | op8 p95 |")
    print("|---|---|---|---|---|---|---|")
    for a, b in zip(res["op10"], res["op8"]):
        print(f"| {a[0]} | {a[1]:.3f} | {a[2]:.3f} | {a[3]:.3f} | {b[1]:.3f} | {b[2]:.3f} | {b[3]:.3f} |")
    print()


# The UTIL devkit's tag antenna in the vehicle body frame (util-tdoa/README.md): the ground truth is
# the body origin's pose, the UWB estimates are of the antenna.
UTIL_LEVER = "-0.01245,0.00127,0.0908"


def util(rtls, data, extra):
    u = f"{data}/util-tdoa"
    dev = {"0425-traj13", "0425-traj14", "0425-traj1", "0425-traj2"}
    flights = [f"0425-traj{i}" for i in list(range(1, 7)) + list(range(13, 18))]
    print("### UTIL TDOA: 3-D error over the airborne part (truth z > 0.3 m), UWB only\n")
    print("Tuned on the dev flights marked *; the others were not looked at while tuning. Same options for all.\n")
    print("| flight | mode | filter | n | RMSE 3D (m) | median (m) | p95 (m) | re-inits | coasted | in 99 % ellipsoid | > 1 m (unflagged) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    summary = {}
    for stem in flights:
        truth = f"{TMP}/{stem}.airborne.csv"
        with open(f"{u}/{stem}.gt.csv") as f, open(truth, "w") as g:
            rd = csv.DictReader(f)
            g.write("t,x,y,z,qx,qy,qz,qw\n")
            for r in rd:
                if float(r["z"]) > 0.3:
                    g.write(f"{r['t']},{r['x']},{r['y']},{r['z']},{r['qx']},{r['qy']},{r['qz']},{r['qw']}\n")
        mode = "TDOA3" if int(stem.split("traj")[1]) >= 13 else "TDOA2"
        for flt in ("ekf", "ukf"):
            out = f"{TMP}/{stem}_{flt}.csv"
            r = run([rtls, "track", "--anchors", f"{u}/anchors.csv", "--input", f"{u}/{stem}.tdoa.csv",
                     "--format", "util-tdoa", "--filter", flt, "--model", "cv", *extra, "--out", out])
            reinit = coasted = 0
            with open(out) as f:
                for row in csv.DictReader(f):
                    reinit += "reinitialised" in row["flags"]
                    coasted += "coasted" in row["flags"]
            j = evaluate(rtls, out, truth, 3, lever=UTIL_LEVER)
            body = evaluate(rtls, out, truth, 3)  # against the body origin, as before the lever arm
            tag = "*" if stem in dev else ""
            c = j["consistency"]
            print(f"| {stem}{tag} | {mode} | {flt.upper()} CV | {j['n']} | {j['rmse_3d']:.3f} | {j['median_3d']:.3f} "
                  f"| {j['p95_3d']:.3f} | {reinit} | {coasted} | {100 * c['coverage_99']:.1f} % "
                  f"| {c['large']} ({c['large_unflagged']}) |")
            summary.setdefault((flt, stem in dev), []).append(
                (j["median_3d"], j["rmse_3d"], c["n"], c["coverage_99"] * c["n"], c["large"], c["large_unflagged"], j["n"],
                 body["median_3d"], body["rmse_3d"]))
    print()
    for (flt, is_dev), rows in sorted(summary.items()):
        med = sorted(r[0] for r in rows)
        rmse = sorted(r[1] for r in rows)
        n_cov = sum(r[2] for r in rows)
        inside = sum(r[3] for r in rows)
        print(f"- {flt.upper()} on {'dev' if is_dev else 'unseen'} flights: median of per-flight medians "
              f"{med[len(med)//2]:.3f} m, worst {med[-1]:.3f} m; per-flight RMSE median {rmse[len(rmse)//2]:.3f} m, "
              f"worst {rmse[-1]:.3f} m; {100 * inside / max(1, n_cov):.1f} % of {n_cov} fixes inside their 99 % "
              f"ellipsoid; {sum(r[4] for r in rows)} fixes > 1 m off, {sum(r[5] for r in rows)} of them unflagged "
              f"(against the body origin: medians {sorted(r[7] for r in rows)[len(rows)//2]:.3f} m, RMSE median "
              f"{sorted(r[8] for r in rows)[len(rows)//2]:.3f} m)")
    print()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rtls", default="build/bin/rtls")
    ap.add_argument("--data", default="../shared/data")
    ap.add_argument("--only", choices=["bielefeld", "util"])
    ap.add_argument("--util-args", default="", help="extra rtls track options for UTIL (default: none, the defaults)")
    a = ap.parse_args()
    if a.only in (None, "bielefeld"):
        lab(a.rtls, a.data)
        hall(a.rtls, a.data)
    if a.only in (None, "util"):
        util(a.rtls, a.data, a.util_args.split())


if __name__ == "__main__":
    main()
