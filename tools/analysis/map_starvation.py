#!/usr/bin/python3
"""Map starvation of `slambot mc` batches: how many features the map filter fused per frame
(metrics.csv `matched`), beside the batch's camera pose ANEES, tracker ANEES and
classification figures (mc_summary.json). docs/results.md, "Map maintenance".

  tools/analysis/map_starvation.py [--min-fused 12] LABEL=FOLDER [LABEL=FOLDER ...]

For each batch: the share of run-frames fusing at least --min-fused features (pooled over
runs), the worst run's share, the share in each quarter of the run, the pooled camera pose
ANEES and the share of frames whose ANEES is inside its 95% band, the tracker ANEES, and
precision, recall, false-alarm rate and undecided share of the final classification view.
A second table relates the two: the frames whose batch pose ANEES (anees.csv) is inside,
above and below its band, and the mean number of features fused per run in each, so that
one can see whether the frames out of band are the thin ones.
"""
import argparse
import csv
import glob
import json
import os
import sys


def fused_counts(folder):
    runs = []
    for path in sorted(glob.glob(os.path.join(folder, "runs", "run_*", "metrics.csv"))):
        with open(path) as f:
            runs.append([int(row["matched"]) for row in csv.DictReader(f)])
    return runs


def fmt(x, digits=3):
    return "n/a" if x is None else ("%.*f" % (digits, x))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--min-fused", type=int, default=12)
    ap.add_argument("batches", nargs="+", metavar="LABEL=FOLDER")
    a = ap.parse_args()
    print("| batch | runs | frames fusing >= %d | worst run | by quarter | pose ANEES | frames in band | tracker ANEES "
          "| precision | recall | false-alarm rate | undecided |" % a.min_fused)
    print("| --- " * 12 + "|")
    relation = []
    for item in a.batches:
        label, _, folder = item.partition("=")
        if not folder:
            sys.exit("expected LABEL=FOLDER, got " + item)
        runs = fused_counts(folder)
        if not runs:
            sys.exit(folder + ": no runs/run_*/metrics.csv")
        total = sum(len(r) for r in runs)
        ok = sum(sum(1 for m in r if m >= a.min_fused) for r in runs)
        worst = min(sum(1 for m in r if m >= a.min_fused) / len(r) for r in runs)
        quarters = []
        for q in range(4):
            n = k = 0
            for r in runs:
                lo, hi = q * len(r) // 4, (q + 1) * len(r) // 4
                n += hi - lo
                k += sum(1 for m in r[lo:hi] if m >= a.min_fused)
            quarters.append(k / n if n else 0.0)
        with open(os.path.join(folder, "mc_summary.json")) as f:
            s = json.load(f)
        pose = s["anees"]["pose"]
        tracker = s["anees"].get("tracker", {})
        c = s.get("classification", {}).get("final", {})
        fa = c.get("false_alarm", {})
        print("| %s | %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            label, len(runs), fmt(ok / total), fmt(worst), " / ".join(fmt(q, 2) for q in quarters),
            fmt(pose.get("pooled"), 2), fmt(pose.get("fraction_inside")), fmt(tracker.get("pooled"), 1),
            fmt(c.get("precision")), fmt(c.get("recall")), fmt(fa.get("rate"), 4), fmt(c.get("undecided_share"))))
        groups = {"inside": [], "above": [], "below": []}
        with open(os.path.join(folder, "anees.csv")) as f:
            for row in csv.DictReader(f):
                k = int(row["frame"])
                v = float(row["anees_pose"])
                g = "inside" if row["pose_inside"] == "1" else ("above" if v > float(row["pose_upper"]) else "below")
                groups[g].append(sum(r[k] for r in runs if k < len(r)) / len(runs))
        relation.append((label, groups))
    print()
    print("| batch | frames inside | mean fused | frames above | mean fused | frames below | mean fused |")
    print("| --- " * 7 + "|")
    for label, g in relation:
        n = sum(len(v) for v in g.values())
        cells = []
        for key in ("inside", "above", "below"):
            cells += [fmt(len(g[key]) / n), fmt(sum(g[key]) / len(g[key]), 1) if g[key] else "n/a"]
        print("| %s | %s |" % (label, " | ".join(cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
