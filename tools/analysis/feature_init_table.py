#!/usr/bin/python3
"""The comparison table of feature initialisation (docs/results.md, "Delayed particle
initialisation") from `slambot mc` output folders.

  tools/analysis/feature_init_table.py LABEL=FOLDER [LABEL=FOLDER ...]

Per folder: the batch's pose ANEES and fraction of frames in its 95% band (mc_summary.json),
position and orientation RMSE, pooled landmark ANEES, runs diverged, and from every run's
summary.json the "feature_init" counters summed over the runs: features started, lost before a
first EKF update (share of started), particle candidates converted, and the mean frames from the pixel that
started a feature to its first accepted update. Prints one markdown row per folder.
"""
import glob
import json
import math
import os
import sys


def row(label, folder):
    mc = json.load(open(os.path.join(folder, "mc_summary.json")))
    pose = mc["anees"]["pose"]
    lm = mc["anees"]["landmark"]
    started = lost = converted = given_up = first = frames_sum = 0
    runs = 0
    for path in sorted(glob.glob(os.path.join(folder, "runs", "run_*", "summary.json"))):
        s = json.load(open(path))
        fi = s.get("feature_init")
        if fi is None:
            continue
        runs += 1
        started += fi["started"]
        lost += fi["lost_in_init"]
        converted += fi["converted"]
        given_up += fi["given_up"]
        first += fi["first_updates"]
        frames_sum += fi["first_update_frames_sum"]
    fmt = lambda v, f="%.2f": "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else f % v
    cells = [
        label,
        str(mc["runs"] if isinstance(mc["runs"], int) else runs),
        fmt(pose["pooled"]),
        fmt(pose["fraction_inside"]),
        fmt(mc["rmse"]["position_m"], "%.4f"),
        fmt(math.degrees(mc["rmse"]["orientation_rad"]) if mc["rmse"]["orientation_rad"] is not None else None, "%.3f"),
        fmt(lm["pooled"]),
        str(mc["diverged"]["count"]),
        str(started) if runs else "n/a",
        "%d (%.2f)" % (lost, lost / started) if started else "n/a",
        str(converted),
        "%.2f" % (frames_sum / first) if first else "n/a",
    ]
    return "| " + " | ".join(cells) + " |"


def main(argv):
    if len(argv) < 2 or any("=" not in a for a in argv[1:]):
        sys.stderr.write(__doc__)
        return 2
    print("| initialisation | runs | pose ANEES | in band | position RMSE [m] | orientation RMSE [deg] | "
          "landmark ANEES | diverged | started | lost in init (share) | converted | frames to first update |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for a in argv[1:]:
        label, folder = a.split("=", 1)
        if not os.path.isfile(os.path.join(folder, "mc_summary.json")):
            sys.stderr.write("%s: no mc_summary.json (expected a `slambot mc` output folder)\n" % folder)
            return 2
        print(row(label, folder))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
