#!/usr/bin/python3
"""Splits the world NEES of trackers that ride on the SLAM camera into the tracker's own
(camera-relative) part and the camera's, from slambot run folders (trackers.csv, est_cam.tum,
est_cam_cov.txt, truth_cam.tum).

The scorer's world covariance is C = C_own + J_pose P_pose J_pose^T (tracker and camera taken
as uncorrelated, docs/bot.md section 9). Here C_own is recovered and the tracker's estimate is
compared with the truth in the camera frame: p_c = R^T (p_w - t), v_c = R^T v_w, the estimate
with the estimated pose, the truth with the true pose. 'relative NEES' (6 dof) uses
R^T C_own R; a tracker that is consistent relative to its camera has mean 6 there. The
'world NEES' and the NEES of the world error with C_own alone are printed beside it.

Usage: bot_relative_nees.py [--min-age N] FOLDER..."""
import csv, sys
import numpy as np

def quat_to_R(q):
    x, y, z, w = q
    return np.array([[1 - 2*(y*y + z*z), 2*(x*y - z*w), 2*(x*z + y*w)],
                     [2*(x*y + z*w), 1 - 2*(x*x + z*z), 2*(y*z - x*w)],
                     [2*(x*z - y*w), 2*(y*z + x*w), 1 - 2*(x*x + y*y)]])

def hat(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])

def read_tum(path):
    out = {}
    for line in open(path):
        if line.startswith('#'): continue
        a = [float(s) for s in line.split()]
        out[round(a[0], 6)] = (np.array(a[1:4]), quat_to_R(a[4:8]))
    return out

def read_cov(path):
    out = {}
    for line in open(path):
        if line.startswith('#'): continue
        a = [float(s) for s in line.split()]
        P = np.zeros((6, 6)); k = 1
        for i in range(6):
            for j in range(i, 6):
                P[i, j] = P[j, i] = a[k]; k += 1
        out[round(a[0], 6)] = P
    return out

def main():
    args = sys.argv[1:]
    min_age = 10
    if args and args[0] == '--min-age':
        min_age = int(args[1]); args = args[2:]
    rel, world, own, rel_pos, rel_vel, eig = [], [], [], [], [], []
    for folder in args:
        est = read_tum(folder + '/est_cam.tum'); tru = read_tum(folder + '/truth_cam.tum')
        pc = read_cov(folder + '/est_cam_cov.txt')
        first = {}
        with open(folder + '/trackers.csv') as f:
            r = csv.reader(f); names = next(r); ix = {k: i for i, k in enumerate(names)}
            covk = [k for k in names if k.startswith('cov_')]
            for row in r:
                tid = int(row[ix['id']]); fr = int(row[ix['frame']])
                first.setdefault(tid, fr)
                if fr - first[tid] < min_age or row[ix['nees']] == '': continue
                t = round(float(row[ix['t']]), 6)
                if t not in est: continue
                y = np.array([float(row[ix[k]]) for k in ['x', 'y', 'z', 'vx', 'vy', 'vz']])
                yt = np.array([float(row[ix[k]]) for k in ['true_x', 'true_y', 'true_z', 'true_vx', 'true_vy', 'true_vz']])
                c = [float(row[ix[k]]) for k in covk]
                C = np.zeros((6, 6)); k = 0
                for i in range(6):
                    for j in range(i, 6):
                        C[i, j] = C[j, i] = c[k]; k += 1
                te, Re = est[t]; tt, Rt = tru[t]; Pp = pc[t]
                p_c = Re.T @ (y[:3] - te); v_c = Re.T @ y[3:]
                J = np.zeros((6, 6)); J[:3, :3] = np.eye(3); J[:3, 3:] = -Re @ hat(p_c); J[3:, 3:] = -Re @ hat(v_c)
                Cown = C - J @ Pp @ J.T
                B = np.zeros((6, 6)); B[:3, :3] = Re; B[3:, 3:] = Re
                Crel = B.T @ Cown @ B
                e_rel = np.concatenate([Rt.T @ (yt[:3] - tt) - p_c, Rt.T @ yt[3:] - v_c])
                try:
                    rel.append(e_rel @ np.linalg.solve(Crel, e_rel))
                    rel_pos.append(e_rel[:3] @ np.linalg.solve(Crel[:3, :3], e_rel[:3]))
                    rel_vel.append(e_rel[3:] @ np.linalg.solve(Crel[3:, 3:], e_rel[3:]))
                    lam, V = np.linalg.eigh(Crel); o = np.argsort(lam)[::-1]
                    eig.append([(V[:, i] @ e_rel) ** 2 / lam[i] for i in o])
                    e_w = yt - y
                    world.append(float(row[ix['nees']]))
                    own.append(e_w @ np.linalg.solve(Cown, e_w))
                except np.linalg.LinAlgError:
                    pass
    rel = np.array(rel)
    print(f'tracker-frames {len(rel)} (age >= {min_age}), runs {len(args)}')
    print(f'  world NEES (scorer, 6): mean {np.mean(world):.2f} median {np.median(world):.2f}')
    print(f'  world error with the tracker covariance alone: mean {np.mean(own):.2f} median {np.median(own):.2f}')
    print(f'  relative NEES (6): mean {rel.mean():.2f} median {np.median(rel):.2f}; position (3) {np.mean(rel_pos):.2f}, velocity (3) {np.mean(rel_vel):.2f}')
    print('  relative, along eigenvectors (largest sd first):', ' '.join(f'{x:.2f}' for x in np.mean(eig, 0)))

main()
