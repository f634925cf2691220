#!/usr/bin/python3
"""How hard the moving objects accelerate, from the truth_objects.csv of `slambot simulate` folders.

Usage: walker_accel.py FOLDER...

Per object (pooled over the folders): the velocity change between consecutive frames |dv| [m/s]
and the acceleration it implies, |dv| * frame rate [m/s^2], as the largest value, the 99% and
99.9% quantiles, and the share of frames above 3 and 10 m/s^2. A pedestrian accelerates at
about 1-3 m/s^2; a velocity that changes by tens of m/s^2 within a frame is a contact or a
behaviour that switches its command, which no Gaussian manoeuvre model describes."""
import csv, sys
import numpy as np

def main():
    per = {}
    for folder in sys.argv[1:]:
        rows = {}
        with open(folder + '/truth_objects.csv') as f:
            r = csv.DictReader(f)
            for row in r:
                rows.setdefault(row['name'], []).append((int(row['frame']), float(row['t']),
                                                         float(row['vx']), float(row['vy'])))
        for name, rs in rows.items():
            rs.sort()
            v = np.array([[x[2], x[3]] for x in rs]); t = np.array([x[1] for x in rs])
            dv = np.linalg.norm(np.diff(v, axis=0), axis=1)
            per.setdefault(name, []).append(dv / np.diff(t))
    for name, parts in per.items():
        a = np.concatenate(parts)
        print(f'{name:18s} frames {len(a):6d}  |a| max {a.max():7.2f}  q99 {np.quantile(a, 0.99):6.2f}  '
              f'q99.9 {np.quantile(a, 0.999):6.2f}  > 3: {np.mean(a > 3.0):.4f}  > 10: {np.mean(a > 10.0):.4f} m/s^2')

main()
