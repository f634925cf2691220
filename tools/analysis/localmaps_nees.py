#!/usr/bin/python3
"""Global-map consistency of a Monte Carlo batch of local-map runs (docs/localmaps.md sec. 6).

Usage: localmaps_nees.py BATCH [FULL_BATCH]
  BATCH       a `slambot mc` folder of a scenario with estimator.local_maps (its runs/run_*
              folders hold global_base_frames.csv and global_features.csv)
  FULL_BATCH  optionally the same scenario and runs with one full EKF (no local_maps): its
              camera NEES at the frame of each base frame is the reference

Base frames: the k-th base frame of each run (k >= 1; B_0 is the world frame) is one 6-dof
NEES; their mean over the N runs that have it (ANEES) is compared with the two-sided 95%
chi-square band of 6N dof / N. With FULL_BATCH the same is done for the full EKF's camera pose
NEES at the same frames of the same runs, and the base frames in band are counted among those
where the full EKF is in band. Features: every feature id of the global maps (known target
left out) gives an ANEES over the runs that mapped it, against its band of 3 dof; pooled over
all feature-runs as well (features of one map are correlated, so the pooled figure is a
summary, not a test)."""
import csv, glob, os, sys
from scipy.stats import chi2


def band(n, dof, p=0.95):
    a = (1 - p) / 2
    return chi2.ppf(a, dof * n) / n, chi2.ppf(1 - a, dof * n) / n


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    runs = sorted(glob.glob(os.path.join(sys.argv[1], 'runs', 'run_*')))
    full = sys.argv[2] if len(sys.argv) > 2 else None
    base = {}   # k -> [(run, nees, frame)]
    feat = {}   # id -> [nees]
    nbase = []
    for r in runs:
        name = os.path.basename(r)
        for b in rows(os.path.join(r, 'global_base_frames.csv')):
            k = int(b['index'])
            if k == 0 or b['nees'] in ('', 'nan'):
                continue
            base.setdefault(k, []).append((name, float(b['nees']), int(b['frame'])))
        nbase.append(sum(1 for _ in rows(os.path.join(r, 'global_base_frames.csv'))))
        for g in rows(os.path.join(r, 'global_features.csv')):
            if g['known'] == '1' or g['nees'] in ('', 'nan'):
                continue
            feat.setdefault(int(g['id']), []).append(float(g['nees']))
    full_nees = {}
    if full:
        for name in {n for v in base.values() for n, _, _ in v}:
            m = rows(os.path.join(full, 'runs', name, 'metrics.csv'))
            full_nees[name] = {int(x['frame']): float(x['nees_pose']) for x in m if x['nees_pose'] not in ('', 'nan')}
    print('runs %d, base frames per run %d-%d' % (len(runs), min(nbase) - 1, max(nbase) - 1))
    print('%4s %5s %10s %20s %6s %12s %6s' % ('k', 'runs', 'ANEES', '95% band', 'in', 'full ANEES', 'in'))
    inside = total = inside_where_full = full_in = 0
    for k in sorted(base):
        v = base[k]
        n = len(v)
        if n < 2:
            continue
        lo, hi = band(n, 6)
        a = sum(x for _, x, _ in v) / n
        ok = lo <= a <= hi
        total += 1
        inside += ok
        fa, fok = float('nan'), None
        if full:
            fv = [full_nees[name].get(fr) for name, _, fr in v]
            fv = [x for x in fv if x is not None]
            if len(fv) == n:
                fa = sum(fv) / n
                fok = lo <= fa <= hi
                full_in += fok
                inside_where_full += ok and fok
        print('%4d %5d %10.3f   [%6.3f, %7.3f] %6s %12.3f %6s' % (k, n, a, lo, hi, 'yes' if ok else 'no', fa,
                                                               '' if fok is None else ('yes' if fok else 'no')))
    print('base frames with ANEES in band: %d of %d' % (inside, total))
    if full:
        print('full EKF camera in band at those frames: %d of %d; local-map base frame in band where the full '
              'EKF is: %d of %d' % (full_in, total, inside_where_full, full_in))
    fin = ftot = 0
    pooled = []
    for i, v in feat.items():
        pooled += v
        if len(v) < 2:
            continue
        lo, hi = band(len(v), 3)
        a = sum(v) / len(v)
        ftot += 1
        fin += lo <= a <= hi
    print('features: %d ids in >= 2 runs, ANEES in band for %d (%.3f); pooled mean NEES %.3f over %d feature-runs'
          % (ftot, fin, fin / ftot if ftot else float('nan'), sum(pooled) / len(pooled) if pooled else float('nan'),
             len(pooled)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
