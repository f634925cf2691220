#!/usr/bin/python3
"""Tracker NEES broken down, from the trackers.csv files of slambot run folders.

Usage: bot_nees.py [--min-age N] FOLDER...   (each FOLDER written by `slambot run --out`)

Per tracker-frame (age >= min-age, counted from the tracker's first row): the 6-dof NEES and
its position (3) and velocity (3) parts from the marginal blocks; the error split along the
eigenvectors of P (sorted from largest to smallest sd, 1 dof each); per moving object. The
per-frame pooled mean over every run's trackers is compared with its two-sided 95% chi-square
band (6 dof per value), the fraction of frames inside it reported as `in band`."""
import csv, sys, math
import numpy as np

def band(n, dof=6, p=0.95):
    from scipy.stats import chi2
    a = (1 - p) / 2
    return chi2.ppf(a, dof * n) / n, chi2.ppf(1 - a, dof * n) / n

def main():
    args = sys.argv[1:]
    min_age = 10
    if args and args[0] == '--min-age':
        min_age = int(args[1]); args = args[2:]
    names = None
    per_frame = {}
    n6, n3p, n3v, eig, by_obj, errs = [], [], [], [], {}, []
    for folder in args:
        first = {}
        with open(folder + '/trackers.csv') as f:
            r = csv.reader(f)
            names = next(r)
            ix = {k: i for i, k in enumerate(names)}
            covk = [k for k in names if k.startswith('cov_')]
            for row in r:
                tid = int(row[ix['id']]); fr = int(row[ix['frame']])
                first.setdefault(tid, fr)
                if fr - first[tid] < min_age or row[ix['nees']] == '':
                    continue
                y = np.array([float(row[ix[k]]) for k in ['x', 'y', 'z', 'vx', 'vy', 'vz']])
                t = np.array([float(row[ix[k]]) for k in ['true_x', 'true_y', 'true_z', 'true_vx', 'true_vy', 'true_vz']])
                c = [float(row[ix[k]]) for k in covk]
                P = np.zeros((6, 6)); k = 0
                for i in range(6):
                    for j in range(i, 6):
                        P[i, j] = P[j, i] = c[k]; k += 1
                e = t - y
                v = float(row[ix['nees']])
                n6.append(v)
                n3p.append(e[:3] @ np.linalg.solve(P[:3, :3], e[:3]))
                n3v.append(e[3:] @ np.linalg.solve(P[3:, 3:], e[3:]))
                lam, V = np.linalg.eigh(P)
                order = np.argsort(lam)[::-1]
                eig.append([(V[:, i] @ e) ** 2 / lam[i] for i in order])
                obj = int(row[ix['object']])
                by_obj.setdefault(obj, []).append(v)
                errs.append(e)
                per_frame.setdefault(fr, []).append(v)
    n6 = np.array(n6)
    print(f'tracker-frames {len(n6)} (age >= {min_age}), runs {len(args)}')
    print(f'  NEES 6 dof: mean {n6.mean():.2f} median {np.median(n6):.2f} (chi2_6 median 5.35), '
          f'share > chi2_6(0.99)=16.81: {np.mean(n6 > 16.81):.3f}')
    print(f'  position (3): mean {np.mean(n3p):.2f} median {np.median(n3p):.2f};  velocity (3): mean {np.mean(n3v):.2f} median {np.median(n3v):.2f}')
    E = np.array(eig)
    print('  along eigenvectors of P, largest sd first (1 dof each):', ' '.join(f'{x:.2f}' for x in E.mean(0)))
    print('  medians                                               :', ' '.join(f'{x:.2f}' for x in np.median(E, 0)))
    for o in sorted(by_obj):
        a = np.array(by_obj[o])
        print(f'  object {o:2d}: {len(a):6d} values, mean {a.mean():9.2f}, median {np.median(a):.2f}')
    er = np.array(errs)
    print('  RMSE position %.3f m, velocity %.3f m/s' % (math.sqrt(np.mean(np.sum(er[:, :3]**2, 1))), math.sqrt(np.mean(np.sum(er[:, 3:]**2, 1)))))
    inside = 0
    for fr, vals in per_frame.items():
        lo, hi = band(len(vals))
        m = np.mean(vals)
        inside += lo <= m <= hi
    print(f'  frames with pooled ANEES in its 95% band: {inside}/{len(per_frame)} = {inside / max(1, len(per_frame)):.3f}')

main()
