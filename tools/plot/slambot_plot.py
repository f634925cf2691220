#!/usr/bin/python3
"""Plots of a slambot run folder or Monte Carlo folder (docs/plots.md).

    slambot_plot.py DIR [OUT]      write PNGs of DIR into OUT (default DIR)
    slambot_plot.py --self-test    check the chi-square quantiles against reference values
    slambot_plot.py --check-errors DIR   check the pose errors against the NEES in metrics.csv

A run folder (`slambot run --out DIR`) gives nees.png, top_view.png (with the trackers of
trackers.csv when there is one) and pose_errors.png, and classification.png when it has a
classification.csv; a
Monte Carlo folder (has anees.csv and mc_summary.json) gives anees.png and, when per-run
mean NEES values are found, nees_histogram.png, and for a planar robot's batch
heading_sigma.png (pose ANEES against the filter's heading sigma and the true heading RMS,
with the binned table printed; docs/plots.md); an observe folder observe.png, an observe
sweep or a Monte Carlo sweep (`slambot mc --sweep`) sweep.png. Every input is read and checked before
anything is drawn; every PNG is drawn to a temporary name and all are renamed only once
all of them are complete, so bad input leaves no PNG behind.

Exit codes: 0 written, 1 failure while drawing or writing, 2 bad input (a message on
stderr names the file, the line or column, and what was expected).

Needs only numpy and matplotlib (Agg backend, headless); call it with /usr/bin/python3.
"""

import json
import math
import os
import sys

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2


class BadInput(Exception):
    """An input file is missing or does not have the expected content."""


# ---------------------------------------------------------------------------------------
# Chi-square quantiles without scipy: the regularized lower incomplete gamma function
# P(a, x) (series for x < a + 1, Lentz continued fraction for Q = 1 - P otherwise;
# Numerical Recipes, 3rd ed., sec. 6.2), and its inverse in x by bisection.

def _gamma_p(a, x):
    """Regularized lower incomplete gamma P(a, x) = gamma(a, x) / Gamma(a), a > 0."""
    if x <= 0.0:
        return 0.0
    log_prefactor = a * math.log(x) - x - math.lgamma(a)
    if x < a + 1.0:
        # P = x^a e^-x / Gamma(a + 1) * sum_n x^n / ((a+1)...(a+n))
        term = 1.0 / a
        total = term
        n = 1
        while n < 100000:
            term *= x / (a + n)
            total += term
            if abs(term) < abs(total) * 1e-17:
                break
            n += 1
        return min(1.0, total * math.exp(log_prefactor))
    # Q = x^a e^-x / Gamma(a) * 1 / (x + 1 - a - 1 (1 - a) / (x + 3 - a - ...)), modified Lentz.
    tiny = 1e-300
    b = x + 1.0 - a
    c = 1.0 / tiny
    d = 1.0 / b
    h = d
    i = 1
    while i < 100000:
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        if abs(d) < tiny:
            d = tiny
        c = b + an / c
        if abs(c) < tiny:
            c = tiny
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-16:
            break
        i += 1
    return max(0.0, 1.0 - math.exp(log_prefactor) * h)


def chi2_cdf(x, dof):
    """P(X <= x) for X ~ chi2(dof)."""
    return _gamma_p(0.5 * dof, 0.5 * x)


def chi2_quantile(p, dof):
    """x with chi2_cdf(x, dof) = p, 0 < p < 1, by bisection (relative tolerance 1e-13)."""
    if not 0.0 < p < 1.0 or dof <= 0:
        raise ValueError("chi2_quantile needs 0 < p < 1 and dof > 0")
    lo, hi = 0.0, max(1.0, float(dof))
    while chi2_cdf(hi, dof) < p:
        lo, hi = hi, 2.0 * hi
    for _ in range(400):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-13 * hi:
            break
    return 0.5 * (lo + hi)


def chi2_band(dof, runs=1, confidence=0.95):
    """Two-sided band of the mean of `runs` chi2(dof) values (docs/consistency.md)."""
    n = dof * runs
    return (chi2_quantile(0.5 * (1.0 - confidence), n) / runs,
            chi2_quantile(0.5 * (1.0 + confidence), n) / runs)


def self_test():
    """Compare the quantiles with reference values (4 significant decimals, as published)."""
    # Values as printed in chi-square tables (and docs/consistency.md), to their last digit.
    reference = [(0.025, 6, "1.2373"), (0.975, 6, "14.4494"), (0.025, 300, "253.912"), (0.975, 300, "349.874"),
                 (0.025, 3, "0.2158"), (0.975, 3, "9.3484"), (0.025, 2, "0.0506"), (0.975, 2, "7.3778"),
                 (0.5, 1, "0.4549"), (0.975, 150, "185.800")]
    failures = 0
    for p, dof, expected in reference:
        got = chi2_quantile(p, dof)
        decimals = len(expected.split(".")[1])
        ok = abs(got - float(expected)) <= 0.5 * 10.0 ** (-decimals) * 1.0001
        print("chi2_%.3f(%d) = %.6f  expected %s  %s" % (p, dof, got, expected, "ok" if ok else "MISMATCH"))
        failures += 0 if ok else 1
    # The quantile must invert the CDF to full precision, not only to the printed digits.
    for dof in (1, 3, 6, 50, 300, 3000):
        for p in (0.001, 0.025, 0.5, 0.975, 0.999):
            back = chi2_cdf(chi2_quantile(p, dof), dof)
            if abs(back - p) > 1e-10:
                print("cdf(quantile(%g, %d)) = %.15g, expected %g  MISMATCH" % (p, dof, back, p))
                failures += 1
    print("self-test: %s" % ("ok" if failures == 0 else "%d mismatches" % failures))
    return EXIT_OK if failures == 0 else EXIT_FAILURE


# ---------------------------------------------------------------------------------------
# Readers. Each names the file and line of any problem.

def _require_file(folder, name, what):
    path = os.path.join(folder, name)
    if not os.path.isfile(path):
        raise BadInput("%s: missing; expected %s" % (path, what))
    return path


def _parse_float(text, path, line_no, column):
    try:
        return float(text)  # accepts nan, inf
    except ValueError:
        raise BadInput("%s:%d: column '%s': expected a number, got '%s'" % (path, line_no, column, text))


def read_csv(path, required, optional=(), empty_is_nan=False, text=()):
    """Columns of a one-header CSV by name: {name: list of float}. `required` columns must
    be in the header, `optional` ones are read when present; others are ignored. With
    `empty_is_nan` an empty cell is a missing value (nan); columns named in `text` are kept
    as strings."""
    with open(path, "r", encoding="utf-8") as f:
        lines = f.read().splitlines()
    if not lines or not lines[0].strip():
        raise BadInput("%s: empty; expected a header line with the columns %s" % (path, ",".join(required)))
    header = [h.strip() for h in lines[0].split(",")]
    missing = [c for c in required if c not in header]
    if missing:
        raise BadInput("%s:1: missing column %s; expected a header with the columns %s (found: %s)" %
                       (path, ", ".join("'%s'" % c for c in missing), ",".join(required), ",".join(header)))
    wanted = [c for c in list(required) + list(optional) if c in header]
    index = {c: header.index(c) for c in wanted}
    data = {c: [] for c in wanted}
    for line_no, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        fields = line.split(",")
        if len(fields) != len(header):
            raise BadInput("%s:%d: %d fields; expected %d as in the header" % (path, line_no, len(fields), len(header)))
        for c in wanted:
            cell = fields[index[c]].strip()
            if c in text:
                data[c].append(cell)
            elif empty_is_nan and cell == "":
                data[c].append(float("nan"))
            else:
                data[c].append(_parse_float(cell, path, line_no, c))
    return data


def read_numeric_table(path, columns, what):
    """Space-separated numbers with '#' comment lines, `columns` per line (TUM, covariances)."""
    import numpy as np
    rows = []
    with open(path, "r", encoding="utf-8") as f:
        for line_no, line in enumerate(f, start=1):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            fields = s.split()
            if len(fields) != columns:
                raise BadInput("%s:%d: %d values; expected %d (%s)" % (path, line_no, len(fields), columns, what))
            rows.append([_parse_float(v, path, line_no, "%d" % (k + 1)) for k, v in enumerate(fields)])
    if not rows:
        raise BadInput("%s: no data lines; expected lines of %s" % (path, what))
    return np.array(rows)


def read_json(path):
    try:
        with open(path, "r", encoding="utf-8") as f:
            return json.load(f)
    except ValueError as e:
        raise BadInput("%s: not valid JSON (%s)" % (path, e))


# ---------------------------------------------------------------------------------------
# Rotations (Hamilton quaternions, TUM order qx qy qz qw in the files).

def _quat_mul(a, b):
    import numpy as np
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def pose_errors(truth, est):
    """N x 6 errors [p_true - p_est ; Log(R_est^T R_true)] of matched TUM rows (N x 8 each).
    The rotation part comes from q_err = conj(q_est) q_true with w >= 0, so it is exact
    up to an angle of pi."""
    import numpy as np
    def wxyz(tum):
        q = tum[:, [7, 4, 5, 6]]
        return q / np.linalg.norm(q, axis=1, keepdims=True)
    q_est, q_true = wxyz(est), wxyz(truth)
    q_err = _quat_mul(q_est * np.array([1.0, -1.0, -1.0, -1.0]), q_true)
    q_err[q_err[:, 0] < 0] *= -1.0
    v = q_err[:, 1:]
    s = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(s, q_err[:, 0])
    scale = np.where(s > 1e-12, angle / np.maximum(s, 1e-300), 2.0)  # small angle: theta ~ 2 v
    theta = v * scale[:, None]
    return np.hstack([truth[:, 1:4] - est[:, 1:4], theta])


def match_times(t_a, t_b, tol=1e-6):
    """Index pairs (i, j) with |t_a[i] - t_b[j]| <= tol, both increasing."""
    import numpy as np
    j = np.searchsorted(t_b, t_a)
    pairs = []
    for i, k in enumerate(j):
        for c in (k - 1, k):
            if 0 <= c < len(t_b) and abs(t_b[c] - t_a[i]) <= tol:
                pairs.append((i, c))
                break
    return np.array(pairs, dtype=int).reshape(-1, 2)


def upper_triangle_to_matrix(row21):
    import numpy as np
    P = np.zeros((6, 6))
    k = 0
    for i in range(6):
        for j in range(i, 6):
            P[i, j] = P[j, i] = row21[k]
            k += 1
    return P


# ---------------------------------------------------------------------------------------
# Single run.

RUN_FILES = {
    "truth_cam.tum": "the true camera trajectory in TUM format (written by `slambot run --out`)",
    "est_cam.tum": "the estimated camera trajectory in TUM format (written by `slambot run --out`)",
    "est_cam_cov.txt": "per frame t and 21 covariance entries (written by `slambot run --out`)",
    "metrics.csv": "per-frame metrics (written by `slambot run --out`)",
    "landmarks.csv": "the final map (written by `slambot run --out`)",
}

LANDMARK_COLUMNS = ["object", "converged", "x", "y", "z", "cov_xx", "cov_xy", "cov_yy", "true_x", "true_y", "true_z"]
TRACKER_COLUMNS = ["frame", "t", "id", "object", "finite", "x", "y", "cov_x_x", "cov_x_y", "cov_y_y", "true_x", "true_y",
                   "nees"]
CLASSIFICATION_COLUMNS = ["id", "attempt", "truth", "first_frame", "last_frame", "decision_frame", "decision"]
# The top view draws a tracker's 3-sigma ellipse at every k-th frame (frame % k == 0).
TRACKER_ELLIPSE_EVERY = 15


def load_run(folder):
    import numpy as np
    paths = {name: _require_file(folder, name, what) for name, what in RUN_FILES.items()}
    run = {"folder": folder}
    run["truth"] = read_numeric_table(paths["truth_cam.tum"], 8, "t tx ty tz qx qy qz qw")
    run["est"] = read_numeric_table(paths["est_cam.tum"], 8, "t tx ty tz qx qy qz qw")
    cov = read_numeric_table(paths["est_cam_cov.txt"], 22, "t and the 21 upper-triangle covariance entries")
    if cov.shape[0] != run["est"].shape[0] or np.any(np.abs(cov[:, 0] - run["est"][:, 0]) > 1e-6):
        raise BadInput("%s: %d lines whose times differ from the %d poses of %s; expected one line per estimated "
                       "pose" % (paths["est_cam_cov.txt"], cov.shape[0], run["est"].shape[0], paths["est_cam.tum"]))
    run["cov"] = cov
    m = read_csv(paths["metrics.csv"], ["t", "nees_pose", "nees_position", "nees_orientation"], ["frame"])
    run["metrics"] = {k: np.array(v) for k, v in m.items()}
    lm = read_csv(paths["landmarks.csv"], LANDMARK_COLUMNS, ["known"])
    run["landmarks"] = {k: np.array(v) for k, v in lm.items()}
    summary_path = os.path.join(folder, "summary.json")
    run["summary"] = read_json(summary_path) if os.path.isfile(summary_path) else {}
    world_path = os.path.join(folder, "world.json")
    run["world"] = read_json(world_path) if os.path.isfile(world_path) else None
    # Trackers (runs with trackers, `slambot run --out`) and classification (monoslambot).
    trackers_path = os.path.join(folder, "trackers.csv")
    run["trackers"] = None
    if os.path.isfile(trackers_path):
        tr = read_csv(trackers_path, TRACKER_COLUMNS, empty_is_nan=True)
        run["trackers"] = {k: np.array(v) for k, v in tr.items()}
    # Moving objects' truth (a planar robot's robot.objects: `slambot run --out` writes it).
    objects_path = os.path.join(folder, "truth_objects.csv")
    run["objects"] = None
    if os.path.isfile(objects_path):
        ob = read_csv(objects_path, ["frame", "object", "x", "y"])
        run["objects"] = {k: np.array(v) for k, v in ob.items()}
    cls_path = os.path.join(folder, "classification.csv")
    run["classification"] = None
    if os.path.isfile(cls_path):
        cl = read_csv(cls_path, CLASSIFICATION_COLUMNS, text=("truth", "decision"))
        for k, v in cl.items():
            cl[k] = np.array(v)
        bad = [(i, d) for i, d in enumerate(cl["decision"]) if d not in ("static", "moving", "undecided")]
        bad += [(i, d) for i, d in enumerate(cl["truth"]) if d not in ("static", "moving")]
        if bad:
            raise BadInput("%s:%d: '%s'; expected decision static, moving or undecided and truth static or moving" %
                           (cls_path, bad[0][0] + 2, bad[0][1]))
        run["classification"] = cl
    # Local maps (estimator.local_maps): the global map's base frames and features.
    run["local_maps"] = None
    bf_path = os.path.join(folder, "global_base_frames.csv")
    gf_path = os.path.join(folder, "global_features.csv")
    if os.path.isfile(bf_path) and os.path.isfile(gf_path):
        bf = read_csv(bf_path, ["index", "tx", "ty", "c11", "c12", "c22", "true_tx", "true_ty"])
        gf = read_csv(gf_path, ["id", "map", "known", "x", "y", "cov_xx", "cov_xy", "cov_yy", "true_x", "true_y"])
        run["local_maps"] = {"base": {k: np.array(v) for k, v in bf.items()},
                             "features": {k: np.array(v) for k, v in gf.items()}}
    pairs = match_times(run["est"][:, 0], run["truth"][:, 0])
    if len(pairs) == 0:
        raise BadInput("%s: no pose at the times of %s; expected the same frame times" %
                       (paths["est_cam.tum"], paths["truth_cam.tum"]))
    run["pairs"] = pairs
    return run


def is_vislam(folder):
    path = os.path.join(folder, "summary.json")
    if not os.path.isfile(path) or not os.path.exists(os.path.join(folder, "dr_cam.tum")):
        return False
    return read_json(path).get("kind") == "vislam"


def load_vislam(folder):
    """A `slambot vislam --out` folder: the filter's and dead reckoning's camera in the first
    camera's frame, the map, and an optional reference trajectory (kitti_t or TUM) given by
    the environment variable SLAMBOT_PLOT_REFERENCE."""
    import numpy as np
    run = {"folder": folder, "summary": read_json(os.path.join(folder, "summary.json"))}
    for name in ("est_cam.tum", "dr_cam.tum"):
        run[name] = read_numeric_table(_require_file(folder, name, "a camera trajectory"), 8, "t tx ty tz qx qy qz qw")
    lm = read_csv(_require_file(folder, "landmarks.csv", "the map"), ["x", "y", "z", "p_xx", "p_zz"])
    run["landmarks"] = {k: np.array(v) for k, v in lm.items()}
    run["reference"] = None
    ref = os.environ.get("SLAMBOT_PLOT_REFERENCE", "")
    if ref:
        rows = []
        with open(ref) as f:
            for n, line in enumerate(f, 1):
                v = line.split()
                if not v or v[0].startswith("#"):
                    continue
                if len(v) == 13:    # kitti_t: t, then [R | t] row-major
                    rows.append((float(v[4]), float(v[8]), float(v[12])))
                elif len(v) == 8:   # TUM
                    rows.append((float(v[1]), float(v[2]), float(v[3])))
                else:
                    raise BadInput("%s:%d: expected 13 (kitti_t) or 8 (TUM) columns, found %d" % (ref, n, len(v)))
        run["reference"] = np.array(rows)
    return run


def plot_vislam_top_view(run, plt):
    """Top view in the first camera's frame (x right, z forward): the map, dead reckoning,
    the filter and, when given, the reference."""
    fig, ax = plt.subplots(figsize=(8, 8))
    lm = run["landmarks"]
    if lm["x"].size:
        ax.scatter(lm["x"], lm["z"], s=1, c="0.75", label="map (%d landmarks)" % lm["x"].size, rasterized=True)
    dr, est = run["dr_cam.tum"], run["est_cam.tum"]
    ax.plot(dr[:, 1], dr[:, 3], color="tab:orange", lw=1.2, label="dead reckoning")
    ax.plot(est[:, 1], est[:, 3], color="tab:blue", lw=1.5, label="VI-EKF (%s)" % run["summary"].get("mode", "?"))
    if run["reference"] is not None:
        ref = run["reference"]
        ax.plot(ref[:, 0], ref[:, 2], color="k", lw=1.0, ls="--", label="reference")
    ax.plot(est[0, 1], est[0, 3], "ko", ms=4)
    ax.set_xlabel("x (right of the first camera) [m]")
    ax.set_ylabel("z (ahead of the first camera) [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("%s: top view" % os.path.basename(run["summary"].get("dataset", run["folder"])))
    return fig


def _is_planar(summary):
    """A planar robot's run (summary.json nees_dof: a 3-dof pose)."""
    d = summary.get("nees_dof") if isinstance(summary, dict) else None
    return isinstance(d, dict) and d.get("pose") == 3


def _title(run, what):
    s = run["summary"]
    name = s.get("scenario", os.path.basename(os.path.normpath(run["folder"])))
    extra = []
    if "seed" in s:
        extra.append("seed %s" % s["seed"])
    if "run" in s:
        extra.append("run %s" % s["run"])
    if _is_planar(s):
        extra.append("planar robot")
    elif s.get("landmark"):
        extra.append("%s features" % s["landmark"])
    return "%s — %s%s" % (what, name, (" (" + ", ".join(extra) + ")") if extra else "")


def _nees_axis_scale(ax, values, lo, hi):
    """Log y when the values span more than a factor 30 with the band (a diverging filter),
    so both the band and the excursion stay readable; linear otherwise."""
    import numpy as np
    v = np.concatenate([np.asarray(values, float).ravel(), np.asarray(lo, float).ravel(),
                        np.asarray(hi, float).ravel()])
    v = v[np.isfinite(v) & (v > 0)]
    if v.size and v.max() / v.min() > 30.0:
        ax.set_yscale("log")
    else:
        ax.set_ylim(bottom=0)


def plot_nees(run, plt):
    import numpy as np
    m = run["metrics"]
    t = m["t"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for ax, key, label, dof in zip(axes, ["nees_pose", "nees_position", "nees_orientation"],
                                   ["pose", "position", "orientation"], [6, 3, 3]):
        lo, hi = chi2_band(dof)
        v = m[key]
        ok = np.isfinite(v) & (v > 0)
        inside = np.count_nonzero((v >= lo) & (v <= hi))
        scored = np.count_nonzero(np.isfinite(v))
        ax.axhspan(lo, hi, color="tab:green", alpha=0.15, label="95%% band [%.3g, %.3g]" % (lo, hi))
        ax.axhline(dof, color="tab:green", lw=1, ls="--", label="expected value %d" % dof)
        ax.plot(t[ok], v[ok], color="tab:blue", lw=1.2,
                label="NEES (%d of %d frames in band)" % (inside, scored))
        _nees_axis_scale(ax, v[ok], lo, hi)
        ax.set_ylabel("%s NEES\n(%d dof)" % (label, dof))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.85)
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(_title(run, "Camera NEES with single-run 95% chi-square bands").replace(" — ", "\n"), fontsize=11)
    fig.tight_layout()
    return fig


def _ellipse_xy(cx, cy, cxx, cxy, cyy, k=3.0, n=72):
    """Points of the k-sigma ellipse of the 2x2 covariance [[cxx, cxy], [cxy, cyy]]."""
    import numpy as np
    C = np.array([[cxx, cxy], [cxy, cyy]])
    w, V = np.linalg.eigh(C)
    w = np.clip(w, 0.0, None)
    a = np.linspace(0.0, 2.0 * np.pi, n)
    circle = np.vstack([np.cos(a), np.sin(a)])
    pts = V @ (k * np.sqrt(w)[:, None] * circle)
    return cx + pts[0], cy + pts[1]


def _draw_world(ax, world):
    """Walls and obstacles of world.json (a run folder's), in the world's x-y plane."""
    import numpy as np
    if not world:
        return
    first = True
    for w in world.get("walls", []):
        (ax0, ay0), (bx, by) = w["from"], w["to"]
        ax.plot([ax0, bx], [ay0, by], color="saddlebrown", lw=2.5, alpha=0.7, solid_capstyle="butt",
                label="wall" if first else None)
        first = False
    first = True
    for o in world.get("obstacles", []):
        x, y, yaw = o["position"][0], o["position"][1], o.get("yaw", 0.0)
        if o.get("shape") == "circle":
            a = np.linspace(0, 2 * np.pi, 60)
            xs, ys = x + o["radius"] * np.cos(a), y + o["radius"] * np.sin(a)
        else:
            hx, hy = o["size"][0] / 2, o["size"][1] / 2
            cx, cy = np.array([-hx, hx, hx, -hx, -hx]), np.array([-hy, -hy, hy, hy, -hy])
            c, s = np.cos(yaw), np.sin(yaw)
            xs, ys = x + c * cx - s * cy, y + s * cx + c * cy
        ax.fill(xs, ys, color="tan", alpha=0.5, label="obstacle" if first else None)
        first = False


def tracker_paths(T):
    """Per tracker id (in order of first appearance): its rows of trackers.csv, its object
    (the most frequent non-negative one, else -1) and the rows that get an ellipse."""
    import numpy as np
    out = []
    ids, first = np.unique(T["id"], return_index=True)
    for tid in ids[np.argsort(first)]:
        rows = np.flatnonzero(T["id"] == tid)
        rows = rows[np.argsort(T["frame"][rows], kind="stable")]
        objects = T["object"][rows]
        objects = objects[objects >= 0]
        obj = int(np.bincount(objects.astype(int)).argmax()) if objects.size else -1
        ok = (T["finite"][rows] > 0) & np.isfinite(T["x"][rows]) & np.isfinite(T["cov_x_x"][rows])
        ell = rows[ok & (T["frame"][rows].astype(int) % TRACKER_ELLIPSE_EVERY == 0)]
        out.append({"id": int(tid), "object": obj, "rows": rows, "ellipses": ell})
    return out


def _draw_trackers(ax, T, view):
    """The true paths of the tracked features (solid, one colour per moving object; grey for a
    tracker of a static feature) and the trackers' estimated paths (dashed) with their 3-sigma
    x-y ellipses every TRACKER_ELLIPSE_EVERY frames (faint where longer than half the view).
    `view` is (x0, x1, y0, y1). Returns a note for the title."""
    import numpy as np
    import matplotlib
    cmap = matplotlib.colormaps["tab10"] if hasattr(matplotlib, "colormaps") else matplotlib.cm.get_cmap("tab10")
    x0, x1, y0, y1 = view
    long_axis = 0.25 * max(x1 - x0, y1 - y0)  # semi-axis: the ellipse spans half the view
    paths = tracker_paths(T)
    objects = sorted({p["object"] for p in paths if p["object"] >= 0})
    # tab10 colours not used by the rest of the top view first (green, pink, olive, brown).
    order = [2, 6, 8, 5, 1, 9, 0, 3, 4, 7]
    colour = {o: cmap(order[k % 10]) for k, o in enumerate(objects)}
    labelled = set()
    ellipses = skipped = 0
    for p in paths:
        r = p["rows"]
        c = colour.get(p["object"], "dimgray")
        key = p["object"]
        first = key not in labelled
        labelled.add(key)
        true_label = "true paths of the tracked features on object %d" % key if key >= 0 else \
            "true positions of tracked static features"
        est_label = "  its trackers' estimates (dashed), 3-sigma ellipses" if key >= 0 else \
            "  their trackers' estimates (dashed), 3-sigma ellipses"
        # The true path is drawn on top (zorder) but first, so that its legend entry comes first.
        ax.plot(T["true_x"][r], T["true_y"][r], color="white", lw=4.0, alpha=0.9, zorder=4)
        ax.plot(T["true_x"][r], T["true_y"][r], color=c, lw=2.0, alpha=0.95, zorder=5,
                label=true_label if first else None)
        fin = r[(T["finite"][r] > 0) & np.isfinite(T["x"][r])]
        ax.plot(T["x"][fin], T["y"][fin], color=c, lw=0.9, ls="--", alpha=0.7, zorder=3,
                label=est_label if first else None)
        for i in p["ellipses"]:
            C = np.array([[T["cov_x_x"][i], T["cov_x_y"][i]], [T["cov_x_y"][i], T["cov_y_y"][i]]])
            if not np.all(np.isfinite(C)):
                continue
            ellipses += 1
            # An ellipse longer than half the view (a tracker whose depth is still uncertain) is
            # drawn faint, so that it shows the uncertainty without hiding the paths.
            long_one = 3.0 * math.sqrt(max(np.linalg.eigvalsh(C).max(), 0.0)) > long_axis
            skipped += 1 if long_one else 0
            ex, ey = _ellipse_xy(T["x"][i], T["y"][i], C[0, 0], C[0, 1], C[1, 1])
            ax.plot(ex, ey, color=c, lw=0.4 if long_one else 0.8, alpha=0.12 if long_one else 0.7, zorder=3)
    on_objects = sum(1 for p in paths if p["object"] >= 0)
    print("top view      %d trackers (%d on moving objects), %d 3-sigma ellipses (every %d frames), "
          "%d of them longer than half the view (faint)" % (len(paths), on_objects, ellipses, TRACKER_ELLIPSE_EVERY, skipped))
    note = "%d trackers, 3-sigma ellipses every %d frames" % (len(paths), TRACKER_ELLIPSE_EVERY)
    if skipped:
        note += " (%d longer than half the view: faint)" % skipped
    return note


def classification_spans(cl, last_frame):
    """Per classified feature: its truth and the spans (state, frame_from, frame_to) of its
    records: undecided from a record's first frame to its decision (or to its last frame when
    it has none), then the decision until the next attempt starts or the run ends."""
    import numpy as np
    feats = {}
    order = np.lexsort((cl["attempt"], cl["id"]))
    for i in order:
        feats.setdefault(int(cl["id"][i]), []).append(i)
    out = []
    for fid, recs in feats.items():
        spans, truth = [], []
        for k, i in enumerate(recs):
            start = int(cl["first_frame"][i])
            end = int(cl["first_frame"][recs[k + 1]]) if k + 1 < len(recs) else last_frame + 1
            truth.append((str(cl["truth"][i]), start, end))
            dec = str(cl["decision"][i])
            if dec == "undecided" or cl["decision_frame"][i] < 0:
                spans.append(("undecided", start, min(end, int(cl["last_frame"][i]) + 1)))
            else:
                df = int(cl["decision_frame"][i])
                spans.append(("undecided", start, df))
                spans.append((dec, df, end))
        out.append({"id": fid, "spans": spans, "truth": truth,
                    "moving": any(t[0] == "moving" for t in truth)})
    out.sort(key=lambda f: (not f["moving"], f["id"]))
    return out


def plot_classification(run, plt):
    """One row per classified feature against time: the classifier's state (undecided, static,
    moving) as a bar, the truth label of each record as a thin strip under it."""
    import numpy as np
    cl = run["classification"]
    m = run["metrics"]
    t_of = m["t"]
    frames = m["frame"].astype(int) if "frame" in m else np.arange(len(t_of))
    last = int(frames.max()) if frames.size else 0
    t_at = np.full(last + 2, np.nan)
    t_at[frames] = t_of
    dt = np.median(np.diff(t_of)) if t_of.size > 1 else 1.0
    t_at[last + 1] = t_at[last] + dt
    feats = classification_spans(cl, last)
    n = len(feats)
    fig, ax = plt.subplots(figsize=(10, min(2.5 + 0.12 * n, 16)))
    colour = {"undecided": "silver", "static": "tab:blue", "moving": "tab:red"}
    truth_colour = {"static": "lightsteelblue", "moving": "lightcoral"}
    for row, f in enumerate(feats):
        y = n - 1 - row
        for state, a, b in f["spans"]:
            if b > a:
                ax.broken_barh([(t_at[a], t_at[b] - t_at[a])], (y - 0.1, 0.5), color=colour[state], lw=0)
        for state, a, b in f["truth"]:
            if b > a:
                ax.broken_barh([(t_at[a], t_at[b] - t_at[a])], (y - 0.4, 0.22), color=truth_colour[state], lw=0)
    from matplotlib.patches import Patch
    handles = [Patch(color=colour[k], label=("decided " + k) if k != "undecided" else "undecided")
               for k in ("undecided", "static", "moving")]
    handles += [Patch(color=truth_colour[k], label="truth: %s (thin strip)" % k) for k in ("static", "moving")]
    moving_rows = sum(1 for f in feats if f["moving"])
    if 0 < moving_rows < n:
        ax.axhline(n - moving_rows - 0.5, color="black", lw=0.6)
    step = max(1, n // 40)
    ax.set_yticks([n - 1 - r for r in range(0, n, step)])
    ax.set_yticklabels([str(feats[r]["id"]) for r in range(0, n, step)], fontsize=7)
    ax.set_ylim(-0.6, n - 0.4)
    ax.set_xlim(t_at[0], t_at[last + 1])
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("feature id (truth moving above the line, static below)")
    s = run["summary"].get("classification", {}).get("first", {})
    fa = s.get("false_alarm", {})
    note = "%d features, %d records" % (n, len(cl["id"]))
    if s:
        def f3(v):
            return "n/a" if v is None else "%.3f" % v
        note += "; first decisions: precision %s, recall %s, false alarms %s of %s" % (
            f3(s.get("precision")), f3(s.get("recall")), fa.get("alarms", "?"), fa.get("static_decided", "?"))
    ax.set_title(_title(run, "Classification timeline") + "\n" + note, fontsize=10)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, framealpha=0.85)
    ax.grid(True, axis="x", alpha=0.3)
    fig.tight_layout()
    print("classification %d features, %d records" % (n, len(cl["id"])))
    return fig


def plot_top_view(run, plt):
    import numpy as np
    truth, est, L = run["truth"], run["est"], run["landmarks"]
    fig, ax = plt.subplots(figsize=(9, 8))
    planar = _is_planar(run["summary"])
    who = "robot" if planar else "camera"
    ax.plot(truth[:, 1], truth[:, 2], color="black", lw=1.5, label="true %s path" % who)
    ax.plot(est[:, 1], est[:, 2], color="tab:blue", lw=1.2, ls="--", label="estimated %s path" % who)
    if planar:
        # The robot's 3-sigma position ellipses at 16 poses along its estimated path
        # (est_cam_cov.txt: the x-y block of the pose covariance).
        cov = run["cov"]
        for i in np.unique(np.linspace(1, est.shape[0] - 1, 16).astype(int)):
            P = upper_triangle_to_matrix(cov[i, 1:])
            ex, ey = _ellipse_xy(est[i, 1], est[i, 2], P[0, 0], P[0, 1], P[1, 1])
            if np.all(np.isfinite(ex)):
                ax.plot(ex, ey, color="tab:blue", lw=0.8, alpha=0.8)
        ax.plot([], [], color="tab:blue", lw=0.8, label="robot 3-sigma position ellipse (16 poses)")
    ax.plot(truth[0, 1], truth[0, 2], "o", color="black", ms=5, label="start")
    moving = L["object"] >= 0
    known = L["known"] > 0 if "known" in L else np.zeros_like(moving)
    converged = L["converged"] > 0
    finite = np.isfinite(L["x"]) & np.isfinite(L["y"])
    # View: the camera paths, the true features and the converged estimates, so that far,
    # unconverged estimates (depth still unknown) do not shrink everything else to a dot.
    xs = [truth[:, 1], est[:, 1], L["true_x"][np.isfinite(L["true_x"])], L["x"][finite & converged]]
    ys = [truth[:, 2], est[:, 2], L["true_y"][np.isfinite(L["true_y"])], L["y"][finite & converged]]
    T = run.get("trackers")
    if T is not None and T["id"].size:
        xs.append(T["true_x"])
        ys.append(T["true_y"])
    O = run.get("objects")
    if O is not None and O["object"].size:
        xs.append(O["x"])
        ys.append(O["y"])
    xs, ys = np.concatenate(xs), np.concatenate(ys)
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    x0, x1, y0, y1 = xs.min(), xs.max(), ys.min(), ys.max()
    pad = 0.08 * max(x1 - x0, y1 - y0, 0.5)
    x0, x1, y0, y1 = x0 - pad, x1 + pad, y0 - pad, y1 + pad

    groups = [("static feature, converged", ~moving & converged & ~known, "tab:red", "o", 1.0),
              ("static feature, not converged", ~moving & ~converged & ~known, "tab:orange", "o", 0.6),
              ("known target feature", known & ~moving, "tab:purple", "s", 1.0),
              ("feature on a moving object", moving, "tab:cyan", "^", 1.0)]
    for label, sel, color, marker, alpha in groups:
        sel = sel & finite
        if not np.any(sel):
            continue
        for i in np.flatnonzero(sel):
            ex, ey = _ellipse_xy(L["x"][i], L["y"][i], L["cov_xx"][i], L["cov_xy"][i], L["cov_yy"][i])
            if np.all(np.isfinite(ex)):
                ax.plot(ex, ey, color=color, lw=0.6, alpha=0.7 if converged[i] or known[i] else 0.3)
        ax.plot(L["x"][sel], L["y"][sel], marker, color=color, ms=5, alpha=alpha, ls="none",
                label="%s (%d)" % (label, np.count_nonzero(sel)))
    _draw_world(ax, run.get("world"))
    if O is not None and O["object"].size:
        # The true paths of the moving objects (truth_objects.csv), one colour each, the end marked.
        cmap = plt.get_cmap("tab10")
        for i in np.unique(O["object"]).astype(int):
            sel = O["object"] == i
            ax.plot(O["x"][sel], O["y"][sel], color=cmap((i + 3) % 10), lw=1.0, alpha=0.8,
                    label="moving object %d, true path" % i)
            ax.plot(O["x"][sel][-1:], O["y"][sel][-1:], "D", color=cmap((i + 3) % 10), ms=5)
    tsel = np.isfinite(L["true_x"]) & np.isfinite(L["true_y"])
    ax.plot(L["true_x"][tsel], L["true_y"][tsel], "x", color="gray", ms=5, ls="none",
            label="true feature position")
    # Truth-to-estimate links only where the estimate claims to be good (converged or known):
    # unconverged estimates are far along their ray and their links would hide the map.
    for i in np.flatnonzero(tsel & finite & (converged | known)):
        ax.plot([L["true_x"][i], L["x"][i]], [L["true_y"][i], L["y"][i]], color="gray", lw=0.5, alpha=0.6)
    outside = np.count_nonzero(finite & ((L["x"] < x0) | (L["x"] > x1) | (L["y"] < y0) | (L["y"] > y1)))
    ax.plot([], [], color="gray", lw=0.7, label="3-sigma x-y ellipse")
    tracker_note = _draw_trackers(ax, T, (x0, x1, y0, y1)) if T is not None and T["id"].size else None
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    note = "final map: %d features" % len(L["x"])
    if outside:
        note += ", %d estimates outside the view" % outside
    if tracker_note:
        note += "; " + tracker_note
    ax.set_title(_title(run, "Top view (world x-y)") + "\n" + note, fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    fig.tight_layout()
    return fig


def plot_local_maps(run, plt):
    """Top view of the global map of a local-map run (docs/localmaps.md): the true and estimated
    camera paths, each base frame with its 3-sigma position ellipse, and the global map's
    features in the world frame coloured by the local map they came from."""
    import numpy as np
    B, F = run["local_maps"]["base"], run["local_maps"]["features"]
    truth, est = run["truth"], run["est"]
    fig, ax = plt.subplots(figsize=(9, 8))
    ax.plot(truth[:, 1], truth[:, 2], color="black", lw=1.2, label="true camera path")
    ax.plot(est[:, 1], est[:, 2], color="tab:blue", lw=1.0, ls="--", label="estimated camera path")
    cmap = plt.get_cmap("tab10")
    maps = F["map"].astype(int) if F["map"].size else np.zeros(0, dtype=int)
    use = F["known"] == 0
    sc = ax.scatter(F["x"][use], F["y"][use], c=[cmap(m % 10) for m in maps[use]], s=6, alpha=0.8)
    ax.scatter([], [], color="gray", s=6, label="global map features (colour: local map)")
    for i in range(B["index"].size):
        ex, ey = _ellipse_xy(B["tx"][i], B["ty"][i], B["c11"][i], B["c12"][i], B["c22"][i])
        color = cmap(int(B["index"][i]) % 10)
        ax.plot(B["tx"][i], B["ty"][i], "s", color=color, ms=5)
        if np.all(np.isfinite(ex)):
            ax.plot(ex, ey, color=color, lw=1.0)
        ax.annotate("B%d" % int(B["index"][i]), (B["tx"][i], B["ty"][i]), fontsize=7, xytext=(3, 3),
                    textcoords="offset points")
    ax.plot(B["true_tx"], B["true_ty"], "x", color="black", ms=5, label="true base frames")
    ax.plot([], [], "s", color="gray", ms=5, label="base frames, 3-sigma position ellipses")
    _draw_world(ax, run.get("world"))
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(run, "global map of %s local maps (%d base frames, %d features)" %
                        (run["summary"].get("local_maps", {}).get("method", "?"), B["index"].size, int(use.sum()))))
    fig.tight_layout()
    return fig


def plot_pose_errors(run, plt):
    import numpy as np
    pairs = run["pairs"]
    est = run["est"][pairs[:, 0]]
    truth = run["truth"][pairs[:, 1]]
    e = pose_errors(truth, est)
    cov = run["cov"][pairs[:, 0]]
    sd = np.array([np.sqrt(np.clip(np.diag(upper_triangle_to_matrix(r[1:])), 0.0, None)) for r in cov])
    t = est[:, 0]
    names = ["x", "y", "z", "θx (camera x)", "θy (camera y)", "θz (camera z)"]
    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True)
    for k in range(6):
        ax = axes[k % 3, k // 3]
        rot = k >= 3
        scale = 180.0 / math.pi if rot else 1.0
        unit = "deg" if rot else "m"
        inside = np.count_nonzero(np.abs(e[:, k]) <= 3.0 * sd[:, k])
        ax.fill_between(t, -3.0 * sd[:, k] * scale, 3.0 * sd[:, k] * scale, color="tab:green", alpha=0.18,
                        label="±3σ from est_cam_cov.txt")
        ax.plot(t, e[:, k] * scale, color="tab:blue", lw=1.2, label="error (%d of %d within)" % (inside, len(t)))
        ax.axhline(0.0, color="black", lw=0.5)
        ax.set_ylabel("%s error [%s]" % (names[k], unit))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=7)
    axes[0, 0].set_title("position: p_true − p_est (world frame)", fontsize=10)
    axes[0, 1].set_title("orientation: Log(R_estᵀ R_true) (camera frame)", fontsize=10)
    for ax in axes[-1]:
        ax.set_xlabel("time t [s]")
    fig.suptitle(_title(run, "Camera pose errors with ±3σ envelopes"))
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------
# Monte Carlo folder.

MC_STATS = [("pose", 6), ("position", 3), ("orientation", 3), ("tracker", 6)]


def _band_columns(header, stat):
    """Names of the lower and upper band columns of `stat` in anees.csv, or None."""
    for lo, hi in [(stat + "_lower", stat + "_upper"), ("lower_" + stat, "upper_" + stat),
                   ("anees_%s_lower" % stat, "anees_%s_upper" % stat), ("lower_anees_" + stat, "upper_anees_" + stat)]:
        if lo in header and hi in header:
            return lo, hi
    if stat == "pose" and "lower" in header and "upper" in header:
        return "lower", "upper"
    return None


def _per_run_means(folder, summary):
    """Per-run mean pose NEES if the batch recorded it, with each value's run name: from
    mc_summary.json "runs" (a list of objects with mean_nees.pose or mean_nees_pose, and "run"),
    runs.csv (columns mean_nees_pose and run), or the summary.json of per-run subfolders
    (runs/run_NNNN/ as `slambot mc` writes them, or directly in the folder; their "run").
    Returns (values, names) or None when none is found."""
    import numpy as np
    runs = summary.get("runs") if isinstance(summary, dict) else None
    if isinstance(runs, list) and runs and isinstance(runs[0], dict):
        vals, names = [], []
        for i, r in enumerate(runs):
            v = r.get("mean_nees_pose")
            if v is None and isinstance(r.get("mean_nees"), dict):
                v = r["mean_nees"].get("pose")
            vals.append(float("nan") if v is None else float(v))
            names.append(str(r.get("run", i)))
        if any(np.isfinite(vals)):
            return np.array(vals), names
    path = os.path.join(folder, "runs.csv")
    if os.path.isfile(path):
        d = read_csv(path, [], ["mean_nees_pose", "run"])
        if "mean_nees_pose" in d:
            v = np.array(d["mean_nees_pose"])
            names = ["%d" % r for r in d["run"]] if "run" in d else [str(i) for i in range(v.size)]
            return v, names
    vals, names = [], []
    for parent in (os.path.join(folder, "runs"), folder):  # `slambot mc` writes runs/run_NNNN/
        if not os.path.isdir(parent):
            continue
        for name in sorted(os.listdir(parent)):
            p = os.path.join(parent, name, "summary.json")
            if ".partial" in name or not os.path.isfile(p):
                continue
            s = read_json(p)
            v = s.get("mean_nees", {}).get("pose") if isinstance(s.get("mean_nees"), dict) else None
            vals.append(float("nan") if v is None else float(v))
            names.append(str(s.get("run", name)))
        if vals:
            break
    return (np.array(vals), names) if vals else None


def _worst_run(mc):
    """(name, mean pose NEES) of the run with the largest mean pose NEES, or None."""
    import numpy as np
    if mc.get("per_run") is None:
        return None
    v, names = mc["per_run"]
    ok = np.isfinite(v)
    if not np.any(ok):
        return None
    i = int(np.argmax(np.where(ok, v, -np.inf)))
    return names[i], float(v[i])


def load_mc(folder):
    import numpy as np
    anees_path = _require_file(folder, "anees.csv", "per-frame ANEES of the batch (written by `slambot mc`)")
    summary_path = _require_file(folder, "mc_summary.json", "the batch summary (written by `slambot mc`)")
    with open(anees_path, "r", encoding="utf-8") as f:
        first = f.readline().strip()
    header = [h.strip() for h in first.split(",")] if first else []
    required = ["t", "runs"]
    stats = []
    for stat, dof in MC_STATS:
        col = "anees_" + stat
        if col not in header:
            if stat == "pose":
                required.append(col)  # read_csv names it as missing
            continue  # position, orientation and tracker are optional
        band = _band_columns(header, stat)
        if band is None:
            raise BadInput("%s:1: missing band columns for '%s'; expected '%s_lower' and '%s_upper'%s (found: %s)" %
                           (anees_path, col, stat, stat, " (or 'lower' and 'upper')" if stat == "pose" else "",
                            ",".join(header)))
        required += [col] + list(band)
        stats.append((stat, dof, col, band))
    d = read_csv(anees_path, required)
    data = {k: np.array(v) for k, v in d.items()}
    if data["t"].size == 0:
        raise BadInput("%s: no data lines; expected one line per frame" % anees_path)
    # A statistic with no value at all (no camera estimate for trackers on a known camera,
    # no trackers in a MonoSLAM batch) gets no panel.
    stats = [st for st in stats if np.any(np.isfinite(data[st[2]]))]
    if not stats:
        raise BadInput("%s: every ANEES column is empty (nan); nothing to plot" % anees_path)
    summary = read_json(summary_path)
    # The dimension of each statistic as the batch scored it (a planar robot's pose has 3 dof).
    a = summary.get("anees") if isinstance(summary, dict) else None
    if isinstance(a, dict):
        stats = [(st, int(a[st]["dof"]) if isinstance(a.get(st), dict) and isinstance(a[st].get("dof"), int) else dof,
                  col, band) for st, dof, col, band in stats]
    return {"folder": folder, "anees": data, "stats": stats, "summary": summary,
            "per_run": _per_run_means(folder, summary)}


def _mc_title(mc, what):
    import numpy as np
    s = mc["summary"] if isinstance(mc["summary"], dict) else {}
    name = s.get("scenario", os.path.basename(os.path.normpath(mc["folder"])))
    runs = mc["anees"]["runs"]
    n = int(np.nanmax(runs)) if runs.size and any(runs == runs) else 0
    return "%s — %s (%d runs)" % (what, name, n)


def plot_anees(mc, plt):
    import numpy as np
    d = mc["anees"]
    t = d["t"]
    stats = mc["stats"]
    fig, axes = plt.subplots(len(stats) + 1, 1, figsize=(9, 2.6 * (len(stats) + 1)), sharex=True,
                             gridspec_kw={"height_ratios": [3] * len(stats) + [1.4]})
    for ax, (stat, dof, col, (lo_col, hi_col)) in zip(axes, stats):
        v, lo, hi = d[col], d[lo_col], d[hi_col]
        ok = np.isfinite(v) & (v > 0)
        inside = np.count_nonzero((v >= lo) & (v <= hi))
        scored = np.count_nonzero(np.isfinite(v))
        # The band of a frame is that of the number of values averaged there: runs for the
        # camera, tracker (or landmark) values for those.
        what = {"tracker": "tracker values", "landmark": "landmark values"}.get(stat, "runs")
        ax.fill_between(t, lo, hi, color="tab:green", alpha=0.18, step="mid",
                        label="95%% band for the %s at t" % what)
        ax.axhline(dof, color="tab:green", lw=1, ls="--", label="expected value %d" % dof)
        pooled = _pooled(mc, stat)
        ax.plot(t[ok], v[ok], color="tab:blue", lw=1.2,
                label="ANEES%s (%d of %d frames in band, %.3f)" %
                      ("" if pooled is None else ", pooled %.3g" % pooled, inside, scored,
                       inside / scored if scored else float("nan")))
        _nees_axis_scale(ax, v[ok], lo[np.isfinite(lo)], hi[np.isfinite(hi)])
        ax.set_ylabel("%s ANEES\n(%d dof)" % (stat, dof))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.85)
    ax = axes[-1]
    ax.plot(t, d["runs"], color="black", lw=1.0, drawstyle="steps-mid")
    ax.set_ylabel("runs scored")
    from matplotlib.ticker import MaxNLocator
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.set_xlabel("time t [s]")
    title = _mc_title(mc, "ANEES over the Monte Carlo runs")
    worst = _worst_run(mc)
    if worst is not None:
        # A pooled ANEES can sit in its band while one run is far out: name that run.
        title += "\nworst run: %s, mean pose NEES %.3g" % worst
    axes[0].set_title(title, fontsize=10)
    fig.tight_layout()
    return fig


def load_heading_sigma(mc):
    """Planar batches (3-dof pose): per frame, the runs' mean heading sd claimed by the filter
    and the RMS of the true heading error, from runs/run_NNNN/metrics.csv (sd_orientation,
    error_orientation, rad). None for other batches or without per-run folders."""
    import numpy as np
    if not any(st == "pose" and dof == 3 for st, dof, _c, _b in mc["stats"]):
        return None
    parent = os.path.join(mc["folder"], "runs")
    if not os.path.isdir(parent):
        return None
    sds, errs = [], []
    for name in sorted(os.listdir(parent)):
        path = os.path.join(parent, name, "metrics.csv")
        if not os.path.isfile(path):
            continue
        d = read_csv(path, ["sd_orientation", "error_orientation"])
        sds.append(np.array(d["sd_orientation"]))
        errs.append(np.array(d["error_orientation"]))
    if not sds:
        return None
    n = min(min(a.size for a in sds), mc["anees"]["anees_pose"].size)
    sd = np.vstack([a[:n] for a in sds])
    er = np.vstack([a[:n] for a in errs])
    with np.errstate(invalid="ignore"):
        sigma = np.degrees(np.nanmean(sd, axis=0))
        true_rms = np.degrees(np.sqrt(np.nanmean(er * er, axis=0)))
    return {"sigma_deg": sigma, "true_rms_deg": true_rms, "frames": n, "runs": len(sds)}


def heading_sigma_bins(mc, hs, width=0.5):
    """Bailey's study (docs/planar-slam.md sec. 13.2): the frames binned by heading sigma
    (the filter's, then the true RMS), per bin (lower edge, frames, mean ANEES, share above the
    band). Returns {"filter": [...], "true": [...]}."""
    import numpy as np
    d = mc["anees"]
    n = hs["frames"]
    v, hi = d["anees_pose"][:n], d["pose_upper"][:n]
    ok = np.isfinite(v) & np.isfinite(hi)
    out = {}
    for key, x in (("filter", hs["sigma_deg"]), ("true", hs["true_rms_deg"])):
        good = ok & np.isfinite(x)
        rows = []
        if np.any(good):
            edges = np.arange(0.0, np.nanmax(x[good]) + width, width)
            for lo in edges:
                m = good & (x >= lo) & (x < lo + width)
                k = int(np.count_nonzero(m))
                if k:
                    rows.append((float(lo), k, float(np.mean(v[m])), float(np.count_nonzero(v[m] > hi[m])) / k))
        out[key] = rows
    return out


def plot_heading_sigma(mc, hs, plt):
    import numpy as np
    d = mc["anees"]
    n = hs["frames"]
    v, lo, hi = d["anees_pose"][:n], d["pose_lower"][:n], d["pose_upper"][:n]
    ok = np.isfinite(v) & (v > 0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, (x, label) in zip(axes, ((hs["sigma_deg"], "filter's heading sigma (mean over runs) [deg]"),
                                     (hs["true_rms_deg"], "true heading error, RMS over runs [deg]"))):
        g = ok & np.isfinite(x)
        above, below = g & (v > hi), g & (v < lo)
        inside = g & ~above & ~below
        ax.scatter(x[inside], v[inside], s=4, color="tab:green", label="in band (%d)" % np.count_nonzero(inside))
        ax.scatter(x[above], v[above], s=4, color="tab:red", label="above (%d)" % np.count_nonzero(above))
        ax.scatter(x[below], v[below], s=4, color="tab:blue", label="below (%d)" % np.count_nonzero(below))
        band = np.isfinite(lo) & np.isfinite(hi)
        if np.any(band):
            ax.axhline(float(np.median(hi[band])), color="tab:green", lw=1, ls="--", label="95% band")
            ax.axhline(float(np.median(lo[band])), color="tab:green", lw=1, ls="--")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    axes[0].set_ylabel("pose ANEES (3 dof)")
    fig.suptitle(_mc_title(mc, "Pose ANEES against the heading sigma (Bailey et al. 2006)"), fontsize=10)
    fig.tight_layout()
    return fig


def _pooled(mc, stat):
    """The batch's pooled ANEES of `stat` from mc_summary.json, or None."""
    a = mc["summary"].get("anees") if isinstance(mc["summary"], dict) else None
    if isinstance(a, dict) and isinstance(a.get(stat), dict) and isinstance(a[stat].get("pooled"), (int, float)):
        return float(a[stat]["pooled"])
    return None


def plot_nees_histogram(mc, plt):
    import numpy as np
    v = mc["per_run"][0]
    v = v[np.isfinite(v)]
    fig, ax = plt.subplots(figsize=(8, 5))
    from matplotlib.ticker import MaxNLocator
    nbins = int(min(25, max(6, 2 * math.sqrt(v.size))))
    bins = np.logspace(np.log10(max(v.min(), 1e-3)), np.log10(max(v.max(), 1e-3) * 1.001), nbins) \
        if v.min() > 0 and v.max() / v.min() > 20 else nbins
    ax.hist(v, bins=bins, color="tab:blue", alpha=0.75, edgecolor="white", label="%d runs" % v.size)
    if isinstance(bins, np.ndarray):
        ax.set_xscale("log")
    ax.axvline(6.0, color="tab:green", ls="--", label="expected value 6 (consistent filter)")
    ax.axvline(float(np.median(v)), color="tab:red", lw=1, label="median %.3g" % np.median(v))
    worst = _worst_run(mc)
    if worst is not None and v.size > 1:
        ax.axvline(worst[1], color="tab:purple", lw=1, ls=":", label="worst: run %s, %.3g" % worst)
    ax.set_xlabel("mean pose NEES of one run over its frames (6 dof)")
    ax.set_ylabel("number of runs")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(_mc_title(mc, "Per-run mean pose NEES"))
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------
# `slambot observe` folders: observe.csv (one study) and sweep.csv (one row per value).

OBSERVE_COLUMNS = ["t", "bearings", "rank", "index", "pcrb_position", "pcrb_velocity", "runs_scored",
                   "rmse_position", "rmse_velocity", "anees", "anees_lower", "anees_upper"]


def load_observe(folder):
    import numpy as np
    path = _require_file(folder, "observe.csv", "the observability timeline (written by `slambot observe`)")
    d = {k: np.array(v) for k, v in read_csv(path, OBSERVE_COLUMNS, ["rank_estimate", "index_estimate"]).items()}
    if d["t"].size == 0:
        raise BadInput("%s: no data lines; expected one line per frame" % path)
    summary_path = os.path.join(folder, "observe_summary.json")
    summary = read_json(summary_path) if os.path.isfile(summary_path) else {}
    return {"folder": folder, "data": d, "summary": summary}


def plot_observe(obs, plt):
    import numpy as np
    d = obs["data"]
    s = obs["summary"]
    t = d["t"]
    on = d["bearings"] > 0
    has_runs = np.any(d["runs_scored"] > 0)
    n = 3 if has_runs else 2
    fig, axes = plt.subplots(n, 1, figsize=(9, 2.8 * n), sharex=True)
    ax = axes[0]
    idx = d["index"]
    ok = on & np.isfinite(idx) & (idx > 0)
    ax.semilogy(t[ok], idx[ok], color="tab:blue", lw=1.2, label="observability index (truth)")
    if "index_estimate" in d:
        ie = d["index_estimate"]
        oke = np.isfinite(ie) & (ie > 0)
        if np.any(oke):
            ax.semilogy(t[oke], ie[oke], color="tab:orange", lw=1.0, ls="--", label="index along run 0's estimate")
    ax.set_ylabel("sigma_6 / sigma_1")
    ax.grid(True, which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(t[on], d["rank"][on], color="black", lw=1.0, drawstyle="steps-mid", label="rank (truth)")
    ax2.set_ylim(0, 7.5)
    ax2.set_ylabel("rank of O_k (6 = observable)")
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="best", fontsize=8, framealpha=0.85)
    title = "Observability along feature %s — %s" % (s.get("feature", "?"), s.get("scenario", os.path.basename(
        os.path.normpath(obs["folder"]))))
    ax.set_title(title)
    ax = axes[1]
    for col, bound, name, colour in [("rmse_position", "pcrb_position", "position [m]", "tab:blue"),
                                     ("rmse_velocity", "pcrb_velocity", "velocity [m/s]", "tab:red")]:
        b = d[bound]
        okb = np.isfinite(b) & (b > 0)
        ax.semilogy(t[okb], b[okb], color=colour, lw=1.0, ls="--", label="PCRB " + name)
        r = d[col]
        okr = np.isfinite(r) & (r > 0)
        if np.any(okr):
            ax.semilogy(t[okr], r[okr], color=colour, lw=1.2, label="tracker RMSE " + name)
    ax.set_ylabel("error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    if has_runs:
        ax = axes[2]
        v, lo, hi = d["anees"], d["anees_lower"], d["anees_upper"]
        okv = np.isfinite(v) & (v > 0)
        ax.fill_between(t, lo, hi, color="tab:green", alpha=0.18, step="mid", label="95% band for the runs at t")
        ax.axhline(6, color="tab:green", lw=1, ls="--", label="expected value 6")
        ax.plot(t[okv], v[okv], color="tab:blue", lw=1.2, label="tracker ANEES (world position and velocity)")
        _nees_axis_scale(ax, v[okv], lo[np.isfinite(lo)], hi[np.isfinite(hi)])
        ax.set_ylabel("ANEES (6 dof)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.85)
    axes[-1].set_xlabel("time t [s]")
    fig.tight_layout()
    return fig


SWEEP_COLUMNS = ["value", "final_rank", "final_index", "pcrb_position", "rmse_position", "pcrb_velocity",
                 "rmse_velocity"]


def load_sweep(folder):
    import numpy as np
    path = _require_file(folder, "sweep.csv", "the sweep table (written by `slambot observe --sweep`)")
    d = {k: np.array(v) for k, v in read_csv(path, SWEEP_COLUMNS).items()}
    if d["value"].size == 0:
        raise BadInput("%s: no data lines; expected one line per swept value" % path)
    meta_path = os.path.join(folder, "sweep.json")
    meta = read_json(meta_path) if os.path.isfile(meta_path) else {}
    return {"folder": folder, "data": d, "meta": meta}


def plot_sweep(sw, plt):
    import numpy as np
    d = sw["data"]
    key = sw["meta"].get("key", "swept value")
    x = d["value"]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    ax = axes[0]
    idx = d["final_index"]
    ok = np.isfinite(idx) & (idx > 0)
    ax.semilogy(x[ok], idx[ok], "o-", color="tab:blue", label="final observability index")
    for xi, r, i in zip(x, d["final_rank"], idx):
        if np.isfinite(r) and np.isfinite(i) and i > 0:
            ax.annotate("rank %d" % int(r), (xi, i), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_ylabel("sigma_6 / sigma_1")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Observability and final errors against %s — %s" % (key, sw["meta"].get("scenario", "")))
    ax = axes[1]
    for col, bound, name, colour in [("rmse_position", "pcrb_position", "position [m]", "tab:blue"),
                                     ("rmse_velocity", "pcrb_velocity", "velocity [m/s]", "tab:red")]:
        okb = np.isfinite(d[bound]) & (d[bound] > 0)
        ax.semilogy(x[okb], d[bound][okb], "s--", color=colour, mfc="none", label="PCRB " + name)
        okr = np.isfinite(d[col]) & (d[col] > 0)
        if np.any(okr):
            ax.semilogy(x[okr], d[col][okr], "o-", color=colour, label="tracker RMSE " + name)
    ax.set_xlabel(key)
    ax.set_ylabel("final error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------
# `slambot mc --sweep` folders: sweep.csv with one row per grid point (the swept values, then
# the figures of that point's batch) and sweep.json ("kind": "mc_sweep", the keys and values).

MC_SWEEP_FIGURES = ["runs", "completed", "anees_pose", "pose_lower", "pose_upper", "pose_fraction_inside",
                    "rmse_position_m", "rmse_orientation_rad"]
MC_SWEEP_OPTIONAL = ["anees_tracker", "tracker_fraction_inside", "false_alarm_rate", "false_alarm_lower",
                     "false_alarm_upper", "false_alarm_alpha"]


def is_mc_sweep(folder):
    path = os.path.join(folder, "sweep.json")
    if not os.path.isfile(path):
        return False
    meta = read_json(path)
    return isinstance(meta, dict) and meta.get("kind") == "mc_sweep"


def load_mc_sweep(folder):
    """The table of an mc sweep: the values of each key per row (as text, in sweep.json's
    order) and the figure columns as numbers."""
    import numpy as np
    meta = read_json(os.path.join(folder, "sweep.json"))
    keys = meta.get("keys")
    values = meta.get("values")
    if not isinstance(keys, list) or not keys or not isinstance(values, list) or len(values) != len(keys):
        raise BadInput("%s: expected 'keys' and one list of 'values' per key" % os.path.join(folder, "sweep.json"))
    path = _require_file(folder, "sweep.csv", "the sweep table (written by `slambot mc --sweep`)")
    with open(path, "r", encoding="utf-8") as f:
        lines = f.read().splitlines()
    if not lines:
        raise BadInput("%s: empty; expected a header line" % path)
    header = [h.strip() for h in lines[0].split(",")]
    missing = [k for k in keys if k not in header]
    if missing:
        raise BadInput("%s:1: missing the column of swept key %s (found: %s)" %
                       (path, ", ".join("'%s'" % k for k in missing), ",".join(header)))
    rows = [line.split(",") for line in lines[1:] if line.strip()]
    if not rows:
        raise BadInput("%s: no data lines; expected one line per grid point" % path)
    for line_no, r in enumerate(rows, start=2):
        if len(r) != len(header):
            raise BadInput("%s:%d: %d fields; expected %d as in the header" % (path, line_no, len(r), len(header)))
    d = {k: np.array(v) for k, v in read_csv(path, MC_SWEEP_FIGURES, MC_SWEEP_OPTIONAL).items()}
    swept = {k: [r[header.index(k)].strip() for r in rows] for k in keys}
    return {"folder": folder, "meta": meta, "keys": keys, "values": [list(map(str, v)) for v in values],
            "swept": swept, "data": d}


def _as_numbers(texts):
    """The values as floats when every one is a number, else None (a categorical axis)."""
    try:
        return [float(t) for t in texts]
    except ValueError:
        return None


def plot_mc_sweep(sw, plt):
    """Panels against the first key: pooled pose ANEES with the per-frame band of the runs,
    fraction of frames in the band, position and orientation RMSE, and, when present, tracker
    ANEES and the classifier's false-alarm rate with its 95% interval. A second key gives one
    line per value; further keys are held in the title of each line."""
    import numpy as np
    d = sw["data"]
    keys = sw["keys"]
    x_key = keys[0]
    x_values = sw["values"][0]
    numeric = _as_numbers(x_values)
    x_of = {v: (numeric[i] if numeric is not None else float(i)) for i, v in enumerate(x_values)}
    # One line per combination of the other keys' values, in the order of the rows.
    groups = []
    for i in range(len(d["runs"])):
        label = ", ".join("%s = %s" % (k, sw["swept"][k][i]) for k in keys[1:])
        for g in groups:
            if g[0] == label:
                g[1].append(i)
                break
        else:
            groups.append((label, [i]))
    panels = ["anees", "inside", "rmse_position", "rmse_orientation"]
    if "anees_tracker" in d and np.any(np.isfinite(d["anees_tracker"])):
        panels.append("tracker")
    if "false_alarm_rate" in d and np.any(np.isfinite(d["false_alarm_rate"])):
        panels.append("false_alarm")
    fig, axes = plt.subplots(len(panels), 1, figsize=(8.5, 2.5 * len(panels) + 0.6), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    anees_all, band_all = [], []
    for n, (label, idx) in enumerate(groups):
        idx = sorted(idx, key=lambda i: x_of[sw["swept"][x_key][i]])
        x = np.array([x_of[sw["swept"][x_key][i]] for i in idx])
        c = colours[n % len(colours)]
        name = label if label else None
        def line(ax, y):
            ok = np.isfinite(y)
            if np.any(ok):  # a line without values (no trackers at this value) gets no legend entry
                ax.plot(x[ok], y[ok], "o-", color=c, label=name)
        for ax, panel in zip(axes, panels):
            if panel == "anees":
                v, lo, hi = d["anees_pose"][idx], d["pose_lower"][idx], d["pose_upper"][idx]
                ax.fill_between(x, lo, hi, color=c, alpha=0.12,
                                label="95% band of one frame's ANEES over the runs" if n == 0 else None)
                ok = np.isfinite(v)
                ax.plot(x[ok], v[ok], "o-", color=c, label="pooled pose ANEES" + (" (" + label + ")" if label else ""))
                anees_all.append(v)
                band_all += [lo, hi]
            elif panel == "inside":
                line(ax, d["pose_fraction_inside"][idx])
            elif panel == "rmse_position":
                line(ax, d["rmse_position_m"][idx])
            elif panel == "rmse_orientation":
                line(ax, np.degrees(d["rmse_orientation_rad"][idx]))
            elif panel == "tracker":
                line(ax, d["anees_tracker"][idx])
            elif panel == "false_alarm":
                r = d["false_alarm_rate"][idx]
                lo = d.get("false_alarm_lower", r)[idx]
                hi = d.get("false_alarm_upper", r)[idx]
                ok = np.isfinite(r)
                if np.any(ok):
                    ax.errorbar(x[ok], r[ok], yerr=[np.clip(r[ok] - lo[ok], 0, None), np.clip(hi[ok] - r[ok], 0, None)],
                                fmt="o-", color=c, capsize=3, label=name)
    for ax, panel in zip(axes, panels):
        if panel == "anees":
            ax.axhline(6, color="tab:green", lw=1, ls="--", label="expected value 6")
            _nees_axis_scale(ax, np.concatenate(anees_all), np.concatenate(band_all), np.concatenate(band_all))
            ax.set_ylabel("pose ANEES\n(6 dof)")
        elif panel == "inside":
            ax.axhline(0.95, color="tab:green", lw=1, ls="--", label="0.95 (consistent filter)")
            ax.set_ylim(-0.03, 1.03)
            ax.set_ylabel("frames with ANEES\nin its band")
        elif panel == "rmse_position":
            ax.set_ylabel("position\nRMSE [m]")
            ax.set_ylim(bottom=0)
        elif panel == "rmse_orientation":
            ax.set_ylabel("orientation\nRMSE [deg]")
            ax.set_ylim(bottom=0)
        elif panel == "tracker":
            ax.axhline(6, color="tab:green", lw=1, ls="--", label="expected value 6")
            ax.set_ylabel("tracker ANEES\n(6 dof)")
            v = d["anees_tracker"]
            v = v[np.isfinite(v) & (v > 0)]
            if v.size and v.max() / v.min() > 30:
                ax.set_yscale("log")
        elif panel == "false_alarm":
            alpha = d.get("false_alarm_alpha")
            if alpha is not None and np.any(np.isfinite(alpha)):
                ax.axhline(float(np.nanmax(alpha)), color="tab:green", lw=1, ls="--",
                           label="alpha %.3g" % np.nanmax(alpha))
            ax.set_ylabel("false-alarm rate\n(first decisions)")
            ax.set_ylim(bottom=0)
        ax.grid(True, which="both", alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        if labels:
            ax.legend(loc="best", fontsize=7, framealpha=0.85)
    if numeric is None:
        axes[-1].set_xticks([x_of[v] for v in x_values])
        axes[-1].set_xticklabels(x_values)
    axes[-1].set_xlabel(x_key)
    runs = d["runs"]
    n = int(np.nanmax(runs)) if runs.size and np.any(np.isfinite(runs)) else 0
    axes[0].set_title("Monte Carlo sweep — %s, %d runs per point\n%s" %
                      (sw["meta"].get("scenario", ""), n, " x ".join(keys)), fontsize=10)
    fig.tight_layout()
    return fig


# ---------------------------------------------------------------------------------------

MARKER = ".slambot-output.json"


def record_in_marker(out_dir, names):
    """Add the written PNGs to the folder's slambot marker (when it has one), so that a later
    `--force` knows they are slambot's and may replace them (sim/output_dir.hpp)."""
    path = os.path.join(out_dir, MARKER)
    try:
        with open(path) as f:
            marker = json.load(f)
    except (OSError, ValueError):
        return
    if not isinstance(marker, dict) or marker.get("written_by") != "slambot":
        return
    files = set(marker.get("files", [])) | set(names)
    marker["files"] = sorted(files)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(json.dumps(marker, indent=1) + "\n")
    os.replace(tmp, path)


def write_all(figures, out_dir, plt):
    """Draw every figure to a temporary name, then rename them all; nothing is left on failure."""
    temps = []
    try:
        for name, fig in figures:
            tmp = os.path.join(out_dir, ".%s.partial-%d.png" % (name, os.getpid()))
            temps.append((tmp, os.path.join(out_dir, name + ".png")))
            fig.savefig(tmp, dpi=110)
            plt.close(fig)
        for tmp, final in temps:
            os.replace(tmp, final)
        record_in_marker(out_dir, [os.path.basename(final) for _, final in temps])
    finally:
        for tmp, _ in temps:
            if os.path.exists(tmp):
                os.remove(tmp)
    return [final for _, final in temps]


def check_errors(folder):
    """Recompute the pose NEES of a run folder from its TUM files and est_cam_cov.txt and
    compare it with metrics.csv: the errors drawn in pose_errors.png are then the ones the
    scorer used (same convention, same covariance layout)."""
    import numpy as np
    run = load_run(folder)
    pairs = run["pairs"]
    e = pose_errors(run["truth"][pairs[:, 1]], run["est"][pairs[:, 0]])
    t_metrics = run["metrics"]["t"]
    worst, compared = 0.0, 0
    for k, (i, _) in enumerate(pairs):
        j = np.flatnonzero(np.abs(t_metrics - run["est"][i, 0]) <= 1e-6)
        if j.size == 0 or not np.isfinite(run["metrics"]["nees_pose"][j[0]]):
            continue
        P = upper_triangle_to_matrix(run["cov"][i, 1:])
        nees = float(e[k] @ np.linalg.solve(P, e[k]))
        ref = run["metrics"]["nees_pose"][j[0]]
        worst = max(worst, abs(nees - ref) / max(abs(ref), 1e-12))
        compared += 1
    ok = compared > 0 and worst <= 1e-6
    print("check-errors: %d frames, largest relative NEES difference %.3g: %s" %
          (compared, worst, "ok" if ok else "MISMATCH"))
    return EXIT_OK if ok else EXIT_FAILURE



# ---------------------------------------------------------------------------------------
# Several Monte Carlo batches side by side: the RMS position error over the runs and the RMS
# 3-sigma envelope of the estimator's own position covariance, per frame (`slambot plot
# --compare`); e.g. the dead-reckoning baseline against MonoSLAM.

def load_error_envelope(folder):
    import numpy as np
    runs_dir = os.path.join(folder, "runs")
    if not os.path.isdir(runs_dir):
        raise BadInput("%s: no runs/ folder; expected a Monte Carlo folder (`slambot mc`)" % folder)
    errs, sds, t = [], [], None
    name = None
    for run in sorted(os.listdir(runs_dir)):
        path = os.path.join(runs_dir, run, "metrics.csv")
        if not run.startswith("run_") or not os.path.exists(path):
            continue
        d = read_csv(path, ["t", "error_position", "sd_position"])
        e, sd = np.array(d["error_position"]), np.array(d["sd_position"])
        if t is None:
            t = np.array(d["t"])
            try:
                name = read_json(os.path.join(runs_dir, run, "summary.json")).get("estimator")
            except Exception:
                name = None
        if e.size != t.size:
            raise BadInput("%s: %d frames, the batch's first run has %d" % (path, e.size, t.size))
        errs.append(e)
        sds.append(sd)
    if not errs:
        raise BadInput("%s: no complete run folder with metrics.csv under runs/" % folder)
    E, S = np.vstack(errs), np.vstack(sds)
    with np.errstate(invalid="ignore"):
        rms_err = np.sqrt(np.nanmean(E ** 2, axis=0))
        env = 3.0 * np.sqrt(np.nanmean(S ** 2, axis=0))
    label = name or os.path.basename(os.path.normpath(folder))
    return {"folder": folder, "t": t, "rms_error": rms_err, "envelope": env, "runs": len(errs), "label": label}


def plot_error_envelope(batches, plt):
    fig, ax = plt.subplots(1, 1, figsize=(9, 4.5))
    for i, b in enumerate(batches):
        colour = "C%d" % i
        ax.semilogy(b["t"], b["rms_error"], color=colour, lw=1.4,
                    label="%s: RMS position error (%d runs)" % (b["label"], b["runs"]))
        ax.semilogy(b["t"], b["envelope"], color=colour, lw=1.0, ls="--",
                    label="%s: 3-sigma envelope (RMS of the filter's own sd)" % b["label"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Position error and 3-sigma envelope over the runs")
    fig.tight_layout()
    return fig


def plot_anees_compare(mcs, labels, plt):
    """The pose ANEES of several Monte Carlo batches (e.g. one per estimator) in one figure,
    each with the 95% band of its run count (log scale)."""
    import numpy as np
    fig, ax = plt.subplots(figsize=(10, 5.5))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    dofs = set()
    for i, (mc, label) in enumerate(zip(mcs, labels)):
        stat, dof, col, (lo_col, hi_col) = mc["stats"][0]
        dofs.add(dof)
        d = mc["anees"]
        t, v, lo, hi = d["t"], d[col], d[lo_col], d[hi_col]
        ok = np.isfinite(v) & (v > 0)
        inside = np.count_nonzero((v >= lo) & (v <= hi))
        scored = np.count_nonzero(np.isfinite(v))
        c = colors[i % len(colors)]
        ax.plot(t[ok], v[ok], color=c, lw=1.1,
                label="%s: %d of %d frames in band (%.3f), pooled %s" %
                      (label, inside, scored, inside / scored if scored else float("nan"),
                       "%.3g" % _pooled(mc, stat) if _pooled(mc, stat) is not None else "n/a"))
        if i == 0 or not np.allclose(lo, mcs[0]["anees"][mcs[0]["stats"][0][3][0]], equal_nan=True):
            ax.fill_between(t, lo, hi, color="tab:green", alpha=0.15, step="mid",
                            label="95%% band (%d runs)" % int(np.nanmax(d["runs"])) if i == 0 else None)
    for dof in sorted(dofs):
        ax.axhline(dof, color="tab:green", lw=1, ls="--", label="expected value %d" % dof)
    ax.set_yscale("log")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("pose ANEES (%s dof)" % "/".join(str(d) for d in sorted(dofs)))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    ax.set_title(_mc_title(mcs[0], "Pose ANEES of %d batches" % len(mcs)), fontsize=10)
    fig.tight_layout()
    return fig


def compare_main(out_dir, folders):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    try:
        batches = [load_error_envelope(f) for f in folders]
        mcs = [load_mc(f) for f in folders]
        os.makedirs(out_dir, exist_ok=True)
        figures = [("error_envelope", plot_error_envelope(batches, plt)),
                   ("anees_compare", plot_anees_compare(mcs, [b["label"] for b in batches], plt))]
        written = write_all(figures, out_dir, plt)
    except BadInput as e:
        sys.stderr.write("slambot plot: %s\n" % e)
        return EXIT_BAD_INPUT
    except OSError as e:
        sys.stderr.write("slambot plot: %s\n" % e)
        return EXIT_FAILURE
    for path in written:
        print("written       %s" % path)
    return EXIT_OK


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) == 3 and argv[1] == "--check-errors":
        try:
            return check_errors(argv[2])
        except BadInput as e:
            sys.stderr.write("slambot plot: %s\n" % e)
            return EXIT_BAD_INPUT
    if len(argv) >= 4 and argv[1] == "--compare":
        return compare_main(argv[2], argv[3:])
    if len(argv) not in (2, 3) or argv[1].startswith("-"):
        sys.stderr.write("usage: slambot_plot.py DIR [OUT] | --compare OUT DIR... | --self-test | --check-errors DIR\n")
        return EXIT_BAD_INPUT
    folder = argv[1]
    out_dir = argv[2] if len(argv) == 3 else folder
    try:
        if not os.path.isdir(folder):
            raise BadInput("%s: no such folder; expected a run folder (`slambot run --out`), a vislam folder (`slambot vislam --out`), a Monte Carlo folder "
                           "(`slambot mc`), a Monte Carlo sweep (`slambot mc --sweep`) or an observe folder "
                           "(`slambot observe`)" % folder)
        vislam = is_vislam(folder)
        is_mc_sweep_folder = not vislam and is_mc_sweep(folder)
        is_sweep = not is_mc_sweep_folder and os.path.exists(os.path.join(folder, "sweep.csv"))
        is_observe = os.path.exists(os.path.join(folder, "observe.csv"))
        is_mc = os.path.exists(os.path.join(folder, "anees.csv")) or \
            os.path.exists(os.path.join(folder, "mc_summary.json"))
        if vislam:
            data = load_vislam(folder)
        elif is_mc_sweep_folder:
            data = load_mc_sweep(folder)
        elif is_sweep:
            data = load_sweep(folder)
        elif is_observe:
            data = load_observe(folder)
        else:
            data = load_mc(folder) if is_mc else load_run(folder)
    except BadInput as e:
        sys.stderr.write("slambot plot: %s\n" % e)
        return EXIT_BAD_INPUT
    except (OSError, UnicodeDecodeError) as e:
        sys.stderr.write("slambot plot: %s\n" % e)
        return EXIT_BAD_INPUT

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        sys.stderr.write("slambot plot: matplotlib is not available (%s); install python3-matplotlib\n" % e)
        return EXIT_FAILURE
    try:
        os.makedirs(out_dir, exist_ok=True)
        if vislam:
            figures = [("top_view", plot_vislam_top_view(data, plt))]
        elif is_mc_sweep_folder:
            figures = [("sweep", plot_mc_sweep(data, plt))]
        elif is_sweep:
            figures = [("sweep", plot_sweep(data, plt))]
        elif is_observe:
            figures = [("observe", plot_observe(data, plt))]
        elif is_mc:
            figures = [("anees", plot_anees(data, plt))]
            if data["per_run"] is not None and data["per_run"][0].size and any(data["per_run"][0] == data["per_run"][0]):
                figures.append(("nees_histogram", plot_nees_histogram(data, plt)))
            worst = _worst_run(data)
            if worst is not None:
                print("worst run     %s: mean pose NEES %.4g" % worst)
            hs = load_heading_sigma(data)
            if hs is not None:
                figures.append(("heading_sigma", plot_heading_sigma(data, hs, plt)))
                for key, rows in heading_sigma_bins(data, hs).items():
                    for lo_edge, k, mean, share in rows:
                        print("heading sigma %-6s %4.1f-%4.1f deg: %5d frames, ANEES %.3g, above the band %.3f" %
                              (key, lo_edge, lo_edge + 0.5, k, mean, share))
        else:
            figures = [("nees", plot_nees(data, plt)), ("top_view", plot_top_view(data, plt)),
                       ("pose_errors", plot_pose_errors(data, plt))]
            if data.get("classification") is not None and data["classification"]["id"].size:
                figures.append(("classification", plot_classification(data, plt)))
            if data.get("local_maps") is not None:
                figures.append(("local_maps", plot_local_maps(data, plt)))
        written = write_all(figures, out_dir, plt)
    except OSError as e:
        sys.stderr.write("slambot plot: %s\n" % e)
        return EXIT_FAILURE
    except Exception as e:  # a bug or data no plot can show: report it, leave no PNG
        sys.stderr.write("slambot plot: drawing %s failed: %s: %s\n" % (folder, type(e).__name__, e))
        return EXIT_FAILURE
    for path in written:
        print("written       %s" % path)
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main(sys.argv))
