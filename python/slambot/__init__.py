"""slambot from Python: load and validate scenarios, simulate, run estimators and Monte Carlo
batches, and read run and batch folders as numpy arrays. docs/python.md has the tour.

The compiled module (_slambot) does what the CLI does, through the same library calls, so a run
made here writes the files `slambot run` writes; the readers below read any run or batch folder,
whoever wrote it.
"""
import json
import os

import numpy as np

from ._slambot import (ScenarioError, Scenario, __version__, load_scenario, load_scenario_text,
                       mc, metrics_columns, read_metrics, run, simulate)

__all__ = ["ScenarioError", "Scenario", "__version__", "load_scenario", "load_scenario_text", "mc",
           "metrics_columns", "read_metrics", "run", "simulate", "read_run", "read_batch",
           "tum_to_matrices"]


def _require(path, what):
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no {what} (is this a slambot run or batch folder?)")
    return path


def _read_json(path):
    with open(_require(path, os.path.basename(path)), encoding="utf-8") as f:
        return json.load(f)


def _read_csv(path):
    """A CSV file with a header line as a dict of float arrays (nan where empty or 'nan');
    columns that are not numbers (e.g. landmarks.csv's kind) stay strings."""
    with open(_require(path, os.path.basename(path)), encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    out = {}
    for i, name in enumerate(header):
        cells = [r[i] if i < len(r) else "" for r in rows]
        try:
            out[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=float)
        except ValueError:
            out[name] = np.array(cells, dtype=object)
    return out


def tum_to_matrices(tum):
    """(n, 8) TUM rows [t tx ty tz qx qy qz qw] -> (t (n,), T (n,4,4) camera to world)."""
    tum = np.atleast_2d(np.asarray(tum, dtype=float))
    t = tum[:, 0]
    x, y, z, w = tum[:, 4], tum[:, 5], tum[:, 6], tum[:, 7]
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    T = np.zeros((len(t), 4, 4))
    T[:, 0, 0] = 1 - 2 * (y * y + z * z)
    T[:, 0, 1] = 2 * (x * y - w * z)
    T[:, 0, 2] = 2 * (x * z + w * y)
    T[:, 1, 0] = 2 * (x * y + w * z)
    T[:, 1, 1] = 1 - 2 * (x * x + z * z)
    T[:, 1, 2] = 2 * (y * z - w * x)
    T[:, 2, 0] = 2 * (x * z - w * y)
    T[:, 2, 1] = 2 * (y * z + w * x)
    T[:, 2, 2] = 1 - 2 * (x * x + y * y)
    T[:, :3, 3] = tum[:, 1:4]
    T[:, 3, 3] = 1
    return t, T


def read_run(folder):
    """A run folder (`slambot run --out`, a batch's runs/run_NNNN, replay) as a dict:
    summary (summary.json), metrics (metrics.csv's columns as arrays, checked as `mc` reads
    them), and where the run wrote them: t_est/T_wc_est and t_true/T_wc_true (n,4,4) from the
    TUM files, P_pose (n,6,6) from est_cam_cov.txt, landmarks (landmarks.csv's columns)."""
    out = {"folder": folder, "summary": _read_json(os.path.join(folder, "summary.json")),
           "metrics": read_metrics(_require(os.path.join(folder, "metrics.csv"), "metrics.csv"))}
    for name, key in (("est_cam.tum", "est"), ("truth_cam.tum", "true")):
        p = os.path.join(folder, name)
        if os.path.exists(p):
            rows = np.loadtxt(p, comments="#", ndmin=2)
            out["t_" + key], out["T_wc_" + key] = tum_to_matrices(rows) if rows.size else (np.zeros(0), np.zeros((0, 4, 4)))
    p = os.path.join(folder, "est_cam_cov.txt")
    if os.path.exists(p):
        rows = np.loadtxt(p, comments="#", ndmin=2)
        P = np.zeros((rows.shape[0], 6, 6))
        iu = np.triu_indices(6)
        for k in range(rows.shape[0]):
            P[k][iu] = rows[k, 1:22]
            P[k] = P[k] + np.triu(P[k], 1).T
        out["P_pose"] = P
    p = os.path.join(folder, "landmarks.csv")
    if os.path.exists(p):
        out["landmarks"] = _read_csv(p)
    return out


def read_batch(folder, runs=True):
    """A batch folder (`slambot mc`/`merge`) as a dict: batch (batch.json), summary
    (mc_summary.json), anees (anees.csv's columns: the per-frame ANEES and its bands), and with
    runs=True run_ids (the complete runs, in order) and metrics: each metrics.csv column as a
    (runs, frames) array, NaN after a run's last frame."""
    out = {"folder": folder, "batch": _read_json(os.path.join(folder, "batch.json")),
           "summary": _read_json(os.path.join(folder, "mc_summary.json")),
           "anees": _read_csv(os.path.join(folder, "anees.csv"))}
    if not runs:
        return out
    run_dir = os.path.join(folder, "runs")
    names = sorted(d for d in os.listdir(_require(run_dir, "runs/ folder"))
                   if d.startswith("run_") and os.path.exists(os.path.join(run_dir, d, "summary.json")))
    per_run = [read_metrics(os.path.join(run_dir, d, "metrics.csv")) for d in names]
    frames = max((len(m["frame"]) for m in per_run), default=0)
    stacked = {}
    for col in metrics_columns():
        a = np.full((len(per_run), frames), np.nan)
        for i, m in enumerate(per_run):
            a[i, :len(m[col])] = m[col]
        stacked[col] = a
    out["run_ids"] = np.array([int(d[4:]) for d in names], dtype=int)
    out["metrics"] = stacked
    return out
