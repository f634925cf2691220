#!/usr/bin/python3
"""Tables of the moving-object mask study (docs/results.md, "Moving-object mask in the walkers
scene"): one row per `slambot mc` output folder, from its mc_summary.json and the summary.json
of every run.

  tools/analysis/mask_study.py [--runs N] OUT_DIR [OUT_DIR ...]

--runs N scores only runs 0 .. N-1 of each folder (so that batches of different sizes are
compared on the same runs): the pose ANEES per frame and its two-sided 95 % band are then
recomputed from the runs' metrics.csv.

Columns: frames with the camera pose ANEES inside its band and the pooled pose ANEES
(mc_summary.json), the range of the runs' mean pose NEES; tracks on walkers that were ever in the map, summed over the runs (and in
the final maps); the mask's per-pixel precision, recall and F pooled over the runs and the mean
F over runs with a 95 % t interval; its mean registration RMS; the mask's per-track precision
and recall (pooled); the classifier's final-view precision and recall (pooled, MONOSLAMBOT).
"""
import json
import math
import os
import sys

T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
        11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 19: 2.093, 29: 2.045}


def interval(values):
    n = len(values)
    if n < 2:
        return (values[0] if values else float("nan")), float("nan")
    m = sum(values) / n
    s2 = sum((v - m) ** 2 for v in values) / (n - 1)
    return m, T975.get(n - 1, 1.96) * math.sqrt(s2 / n)


def gamma_p(a, x):
    """The regularised lower incomplete gamma function P(a, x) (Numerical Recipes, 6.2)."""
    if x <= 0:
        return 0.0
    gln = math.lgamma(a)
    if x < a + 1:
        term = total = 1.0 / a
        ap = a
        for _ in range(1000):
            ap += 1
            term *= x / ap
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return total * math.exp(-x + a * math.log(x) - gln)
    b, c, d = x + 1 - a, 1e300, 1 / (x + 1 - a)
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1 / d
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return 1 - math.exp(-x + a * math.log(x) - gln) * h


def chi2_quantile(p, dof):
    lo, hi = 0.0, dof + 100 * math.sqrt(dof) + 100
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gamma_p(dof / 2, mid / 2) < p else (lo, mid)
    return 0.5 * (lo + hi)


def pose_anees(runs_dir, names):
    """Pooled pose ANEES and the fraction of frames inside the 95 % band over the runs given."""
    per_frame = {}
    for d in names:
        with open(os.path.join(runs_dir, d, "metrics.csv")) as f:
            head = f.readline().strip().split(",")
            k = head.index("nees_pose")
            for line in f:
                cells = line.strip().split(",")
                v = float(cells[k])
                if v == v:
                    per_frame.setdefault(int(cells[0]), []).append(v)
    n = len(names)
    lo, hi = chi2_quantile(0.025, 6 * n) / n, chi2_quantile(0.975, 6 * n) / n
    frames = [v for v in per_frame.values() if len(v) == n]
    inside = sum(1 for v in frames if lo <= sum(v) / n <= hi)
    pooled = sum(sum(v) for v in frames) / (n * len(frames))
    return pooled, inside / len(frames), (lo, hi)


def ratio(a, b):
    return a / b if b > 0 else float("nan")


def row(folder, first_runs=None):
    runs_dir = os.path.join(folder, "runs")
    names = sorted(os.listdir(runs_dir))
    if first_runs:
        names = names[:first_runs]
    runs = [json.load(open(os.path.join(runs_dir, d, "summary.json"))) for d in names]
    if first_runs:
        pooled, in_band, band = pose_anees(runs_dir, names)
    else:
        pose = json.load(open(os.path.join(folder, "mc_summary.json")))["anees"]["pose"]
        pooled, in_band, band = pose["pooled"], pose["fraction_inside"], None
    out = {"folder": os.path.basename(folder.rstrip("/")), "runs": len(runs), "in_band": in_band,
           "anees": pooled, "band": "%.3f-%.3f" % band if band else "mc_summary",
           "ever_mapped_moving": sum(r["image"]["ever_mapped"]["on_moving_objects"] for r in runs),
           "ever_mapped": sum(r["image"]["ever_mapped"]["tracks"] for r in runs),
           "final_moving": sum(r["final_map"]["on_moving_objects"] for r in runs),
           "run_nees": "%.1f-%.1f" % (min(r["mean_nees"]["pose"] for r in runs), max(r["mean_nees"]["pose"] for r in runs))}
    masks = [r["moving_mask"] for r in runs if "moving_mask" in r]
    if masks:
        tp = sum(m["pixels"]["tp"] for m in masks)
        fp = sum(m["pixels"]["fp"] for m in masks)
        fn = sum(m["pixels"]["fn"] for m in masks)
        out.update(cue=masks[0]["cue"], compensation=masks[0]["compensation"], pose=masks[0]["pose"],
                   pixel_p=ratio(tp, tp + fp), pixel_r=ratio(tp, tp + fn), pixel_f=ratio(2 * tp, 2 * tp + fp + fn),
                   f_runs=interval([m["pixels"]["f"] for m in masks if m["pixels"]["f"] is not None]),
                   registration=interval([m["registration_rms_mean"] for m in masks
                                          if m["registration_rms_mean"] is not None])[0])
        ttp = sum(m["tracks"]["tp"] for m in masks)
        tfp = sum(m["tracks"]["fp"] for m in masks)
        tfn = sum(m["tracks"]["fn"] for m in masks)
        out.update(track_p=ratio(ttp, ttp + tfp), track_r=ratio(ttp, ttp + tfn), track_tp=ttp, track_fp=tfp,
                   track_fn=tfn, withheld=sum(m["withheld_tracks"] for m in masks),
                   held=sum(m["held_mapped_measurements"] for m in masks))
    cls = [r["classification"]["final"] for r in runs if "classification" in r]
    if cls:
        c = [x["confusion"] for x in cls]
        tp = sum(x["truth_moving"]["moving"] for x in c)
        fp = sum(x["truth_static"]["moving"] for x in c)
        fn = sum(x["truth_moving"]["static"] for x in c)
        und = sum(x["truth_moving"]["undecided"] for x in c)
        out.update(cls_p=ratio(tp, tp + fp), cls_r=ratio(tp, tp + fn), cls_tp=tp, cls_fp=fp, cls_fn=fn, cls_und=und)
    return out


def fmt(v):
    if isinstance(v, float):
        return "%.3f" % v
    if isinstance(v, tuple):
        return "%.3f +- %.3f" % v
    return str(v)


def main():
    args = sys.argv[1:]
    first_runs = None
    if args[:1] == ["--runs"]:
        first_runs = int(args[1])
        args = args[2:]
    if not args:
        sys.exit(__doc__)
    for folder in args:
        r = row(folder, first_runs)
        print(" | ".join("%s %s" % (k, fmt(v)) for k, v in r.items()))


if __name__ == "__main__":
    main()
