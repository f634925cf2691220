#!/usr/bin/env python3
"""Reproduce docs/results.md, "Dead reckoning against MonoSLAM", from Python.

Two Monte Carlo batches of scenarios/room_static.yaml (50 runs of 20 s, seed 1), one with the
dead-reckoning baseline and one with MonoSLAM, run through the slambot module; the table's
figures are then computed here with numpy from the runs' own metrics (not taken from
mc_summary.json, which serves as a cross-check), and the figure of RMS position error and
3-sigma envelope is drawn with matplotlib.

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/dead_reckoning_vs_monoslam.py

prints the table rows as docs/results.md has them and writes OUT/dead_reckoning_vs_monoslam.png
(OUT: --out, default out/py_dead_reckoning). tests/python runs it in the default test run.
"""
import argparse
import os
import sys

import numpy as np

import slambot


def length(x):
    """A length with three significant figures, in mm below a metre."""
    return "%.3g mm" % (x * 1e3) if x < 1 else "%.3g m" % x


def batch_figures(batch):
    """The table's figures from the runs' metrics.csv columns ((runs, frames) arrays)."""
    m = batch["metrics"]
    err, nees = m["error_position"], m["nees_pose"]
    per_frame = np.nanmean(nees, axis=0)  # the ANEES of each frame over the runs
    anees = batch["anees"]
    # Cross-checks against what slambot aggregated itself: these must agree to rounding.
    if not np.allclose(per_frame, anees["anees_pose"], rtol=1e-12, atol=0, equal_nan=True):
        raise SystemExit("per-frame ANEES from the runs differs from anees.csv")
    pooled = np.nanmean(nees)
    if abs(pooled - batch["summary"]["anees"]["pose"]["pooled"]) > 1e-9 * pooled:
        raise SystemExit("pooled pose ANEES differs from mc_summary.json")
    lo, hi = anees["pose_lower"], anees["pose_upper"]  # two-sided 95% band of runs x 6 dof
    scored = np.isfinite(per_frame)
    inside = (per_frame >= lo) & (per_frame <= hi) & scored
    with np.errstate(invalid="ignore"):
        return {
            "runs": nees.shape[0],
            "rmse": np.sqrt(np.nanmean(err ** 2)),
            "rms_end": np.sqrt(np.nanmean(err[:, -1] ** 2)),
            "t_end": np.nanmax(m["t"]),
            "anees": pooled,
            "band": (float(np.nanmedian(lo)), float(np.nanmedian(hi))),
            "inside": inside.sum() / scored.sum(),
            "t": m["t"][0],
            "rms_error": np.sqrt(np.nanmean(err ** 2, axis=0)),
            "envelope": 3 * np.sqrt(np.nanmean(m["sd_position"] ** 2, axis=0)),
        }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default="scenarios/room_static.yaml")
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="out/py_dead_reckoning")
    a = ap.parse_args()

    results = {}
    for estimator in ("dead_reckoning", "monoslam"):
        overrides = ["estimator.type=" + estimator]
        scenario = slambot.load_scenario(a.scenario, overrides)
        folder = os.path.join(a.out, estimator)
        slambot.mc(scenario, runs=a.runs, out=folder, jobs=a.jobs, force=True, overrides=overrides)
        results[estimator] = batch_figures(slambot.read_batch(folder))

    band = results["monoslam"]["band"]
    t_end = results["monoslam"]["t_end"]
    print("| estimator | position RMSE over runs and frames | RMS error at %.0f s | pose ANEES (band [%.2f, %.2f]) "
          "| frames in band |" % (t_end, band[0], band[1]))
    print("| --- | --- | --- | --- | --- |")
    for name, r in results.items():
        print("| %s | %s | %s | %.3g | %.2f |" % (name, length(r["rmse"]), length(r["rms_end"]), r["anees"], r["inside"]))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for i, (name, r) in enumerate(results.items()):
        ax.semilogy(r["t"], r["rms_error"], color="C%d" % i, lw=1.4, label="%s: RMS position error (%d runs)" % (name, r["runs"]))
        ax.semilogy(r["t"], r["envelope"], color="C%d" % i, lw=1.0, ls="--", label="%s: 3-sigma envelope" % name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Dead reckoning against MonoSLAM (slambot %s)" % slambot.__version__)
    fig.tight_layout()
    png = os.path.join(a.out, "dead_reckoning_vs_monoslam.png")
    fig.savefig(png, dpi=100)
    print("written %s" % png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
