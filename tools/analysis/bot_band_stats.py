#!/usr/bin/python3
"""The trackers' frames-in-band figure two ways, from the trackers.csv of `slambot run --out` folders.

Usage: bot_band_stats.py [--min-age N] [--null-batches B] FOLDER...   (one folder per run)

pooled    every tracker of age >= min-age of every run at a frame, mean against the band
          chi2(6 N)/N for N values: the statistic of `slambot mc` and of issue 17's bar. Its
          values are not independent (the ~30 trackers of one walker share its motion and the
          camera's error), so the band is far too narrow for it and its size is unknown.
one/run   per frame, one tracker per run: the oldest of age >= min-age (ties: lowest id), chosen
          without looking at its error; N = runs with such a tracker. Runs are independent, so a
          consistent filter's per-frame mean is chi2(6 N)/N and each frame's test has size 5%.
per obj   the same, one tracker per run of each true object separately (-1: static features
          called moving).
The intra-class correlation (one-way ANOVA over the groups run x frame x object) of the NEES and
of its logarithm, and the design effect 1 + (n - 1) ICC: a group of n trackers carries as much
as n / deff independent values (deff = 1: independent; deff = n: one value).
The t band: a per-frame test of mean 6 that takes the spread from the frame's own values, with
its size measured on values resampled from the measured ones scaled to mean 6 (an IMM's NEES is
not chi-square even when the IMM is right: its covariance is a mixture's).
The null: the fraction of frames in band of a consistent filter whose NEES has the measured
lag-1 autocorrelation of the one/run series (|e|^2 with e six Gaussian AR(1) processes,
rho_e = sqrt(rho_NEES)), over B simulated batches with the same runs and frame counts, seed 1."""
import csv, sys, math
import numpy as np
from scipy.stats import chi2

def band(n, dof=6, p=0.95):
    a = (1 - p) / 2
    return chi2.ppf(a, dof * n) / n, chi2.ppf(1 - a, dof * n) / n

def load(folder, min_age):
    first, rows = {}, []
    with open(folder + '/trackers.csv') as f:
        r = csv.reader(f)
        ix = {k: i for i, k in enumerate(next(r))}
        for row in r:
            tid = int(row[ix['id']]); fr = int(row[ix['frame']])
            first.setdefault(tid, fr)
            if fr - first[tid] < min_age or row[ix['nees']] == '' or not math.isfinite(float(row[ix['nees']])):
                continue
            rows.append((fr, tid, int(row[ix['object']]), fr - first[tid], float(row[ix['nees']])))
    return rows

def fraction(per_frame):
    """(fraction of frames inside the band, number of frames, fraction below, fraction above)"""
    inside = below = 0
    for vals in per_frame.values():
        lo, hi = band(len(vals)); m = np.mean(vals)
        inside += lo <= m <= hi; below += m < lo
    n = max(1, len(per_frame))
    return inside / n, len(per_frame), below / n, (n - inside - below) / n

def pick_oldest(rows):
    """frame -> (value, id) of the oldest tracker (ties: lowest id)."""
    best = {}
    for fr, tid, obj, age, v in rows:
        b = best.get(fr)
        if b is None or (age, -tid) > (b[0], -b[1]):
            best[fr] = (age, tid, v)
    return {fr: (b[2], b[1]) for fr, b in best.items()}

def lag1(series):
    num = den = 0.0
    allv = np.concatenate([s for s in series if len(s) > 1])
    mu = allv.mean()
    for s in series:
        s = np.asarray(s) - mu
        num += np.sum(s[1:] * s[:-1]); den += np.sum(s * s)
    return num / den

def main():
    args = sys.argv[1:]
    min_age, batches = 10, 400
    while args and args[0].startswith('--'):
        if args[0] == '--min-age': min_age = int(args[1])
        elif args[0] == '--null-batches': batches = int(args[1])
        args = args[2:]
    runs = [load(f, min_age) for f in args]
    pooled, one, per_obj, one_series, mask = {}, {}, {}, [], []
    all_groups = []
    frames = sorted({r[0] for rows in runs for r in rows})
    fmin, fmax = (frames[0], frames[-1]) if frames else (0, -1)
    for rows in runs:
        for fr, tid, obj, age, v in rows:
            pooled.setdefault(fr, []).append(v)
        sel = pick_oldest(rows)
        for fr, (v, tid) in sel.items():
            one.setdefault(fr, []).append(v)
        # one continuous series per selected tracker, for the autocorrelation
        cur, last_id, last_fr = [], None, None
        for fr in sorted(sel):
            v, tid = sel[fr]
            if tid != last_id or fr != last_fr + 1:
                if cur: one_series.append(cur)
                cur = []
            cur.append(v); last_id, last_fr = tid, fr
        if cur: one_series.append(cur)
        m = np.zeros(fmax - fmin + 1, bool)
        for fr in sel: m[fr - fmin] = True
        mask.append(m)
        objs = sorted({r[2] for r in rows})
        for o in objs:
            sel_o = pick_oldest([r for r in rows if r[2] == o])
            for fr, (v, tid) in sel_o.items():
                per_obj.setdefault(o, {}).setdefault(fr, []).append(v)
        groups = {}
        for fr, tid, obj, age, v in rows:
            groups.setdefault((fr, obj), []).append(v)
        all_groups.extend(np.array(v) for v in groups.values() if len(v) >= 2)
    allv = np.concatenate([np.array(v) for v in pooled.values()]) if pooled else np.array([])
    f_pooled, nf, b_pooled, a_pooled = fraction(pooled)
    f_one, nf1, b_one, a_one = fraction(one)
    onev = np.concatenate([np.array(v) for v in one.values()]) if one else np.array([])
    print(f'runs {len(runs)}, trackers of age >= {min_age}')
    print(f'  pooled : {len(allv)} values, mean {allv.mean():.2f}, median {np.median(allv):.2f}, > 16.81 {np.mean(allv > 16.81):.3f}; '
          f'frames in band {f_pooled:.3f} of {nf} (below {b_pooled:.3f}, above {a_pooled:.3f})')
    print(f'  one/run: {len(onev)} values, mean {onev.mean():.2f}, median {np.median(onev):.2f}, > 16.81 {np.mean(onev > 16.81):.3f}; '
          f'frames in band {f_one:.3f} of {nf1} (below {b_one:.3f}, above {a_one:.3f})')
    for o, pf in sorted(per_obj.items()):
        f, n, fb, fa = fraction(pf); v = np.concatenate([np.array(x) for x in pf.values()])
        print(f'  object {o:2d}: one/run mean {v.mean():8.2f}, median {np.median(v):.2f}, > 16.81 {np.mean(v > 16.81):.3f}; frames in band {f:.3f} of {n} (below {fb:.3f}, above {fa:.3f})')
    # one-way ANOVA of the NEES over groups (run, frame, object): the intra-class correlation
    # and the design effect 1 + (n - 1) ICC of a group's mean (n independent values: 1)
    g = all_groups; k = len(g); N = sum(len(x) for x in g)
    n0 = (N - sum(len(x) ** 2 for x in g) / N) / (k - 1)
    def icc_of(gs):
        mu = np.mean(np.concatenate(gs))
        msb = sum(len(x) * (x.mean() - mu) ** 2 for x in gs) / (k - 1)
        msw = sum(np.sum((x - x.mean()) ** 2) for x in gs) / (N - k)
        return (msb - msw) / (msb + (n0 - 1) * msw)
    icc, iccl = icc_of(g), icc_of([np.log(x) for x in g])
    print(f'  trackers of one object in one frame of one run: {n0:.1f} per group; intra-class correlation of the NEES '
          f'{icc:.2f} (of log NEES {iccl:.2f}); design effect {1 + (n0 - 1) * icc:.1f} ({1 + (n0 - 1) * iccl:.1f})')
    # A band that does not assume chi-square values: per frame, |mean - 6| within
    # t(0.975, N-1) s / sqrt(N), s the frame's sample sd of the one/run values. Its size for
    # values of the measured shape: the same test on batches resampled from the measured
    # one/run values scaled to mean 6 (a consistent filter whose NEES has this distribution).
    from scipy.stats import t as student
    def t_inside(vals):
        n = len(vals)
        if n < 2: return None
        m, sd = np.mean(vals), np.std(vals, ddof=1)
        return abs(m - 6.0) <= student.ppf(0.975, n - 1) * sd / math.sqrt(n)
    res = [t_inside(v) for v in one.values()]; res = [r for r in res if r is not None]
    pool = onev * (6.0 / onev.mean()); rs = np.random.default_rng(2)
    sizes = []
    for v in one.values():
        if len(v) < 2: continue
        sizes += [not t_inside(rs.choice(pool, len(v))) for _ in range(5)]
    chi_in = []
    for v in one.values():
        lo, hi = band(len(v))
        chi_in += [lo <= np.mean(rs.choice(pool, len(v))) <= hi for _ in range(5)]
    print(f'  one/run values of the measured shape scaled to mean 6 (a filter consistent in the mean with this NEES '
          f'distribution): expected frames in the chi-square band {np.mean(chi_in):.3f} (chi-square values: 0.95)')
    print(f'  one/run, t band (no chi-square shape assumed): frames in band {np.mean(res):.3f} of {len(res)}; '
          f'size per frame for values of this shape at mean 6: {np.mean(sizes):.3f} (nominal 0.05)')
    rho = lag1(one_series)
    rho_e = math.sqrt(max(0.0, rho))
    rng = np.random.default_rng(1)
    M = np.array(mask)  # runs x frames
    fr_null = []
    for _ in range(batches):
        e = np.zeros((M.shape[0], 6)); acc = []
        e = rng.standard_normal((M.shape[0], 6))
        inside = total = 0
        for k in range(M.shape[1]):
            e = rho_e * e + math.sqrt(1 - rho_e ** 2) * rng.standard_normal(e.shape)
            sel = M[:, k]
            n = int(sel.sum())
            if n == 0: continue
            m = np.mean(np.sum(e[sel] ** 2, 1)); lo, hi = band(n)
            inside += lo <= m <= hi; total += 1
        fr_null.append(inside / total)
    q = np.quantile(fr_null, [0.01, 0.05, 0.5])
    print(f'  null (consistent filter, lag-1 autocorrelation of the one/run NEES {rho:.3f}, {batches} batches): '
          f'frames in band 1% / 5% / 50% quantiles {q[0]:.3f} / {q[1]:.3f} / {q[2]:.3f}; P(< 0.8) = {np.mean(np.array(fr_null) < 0.8):.3f}')

main()
