#!/usr/bin/python3
"""Consistency of each local map on its own, from a `slambot mc` batch of base_frames runs.

Usage: localmaps_relative_nees.py BATCH   (estimator.local_maps.method: base_frames, no map reopened)

In the base-frame method B_k = B_parent (+) T_rel with T_rel's covariance P_rel independent of
B_parent (docs/localmaps.md sec. 5), so P_rel = J_rel^-1 (P_k - J_b P_parent J_b^T) J_rel^-T
recovers what local map `parent` claimed about its camera's motion, and its truth is
T_parent_true^-1 T_k_true. Per base frame index k (the map that closed it is k-1) the mean over
the runs of the relative-pose NEES (6 dof) and its position part (3 dof): a local map that is
consistent on its own gives about 6 and 3, whatever the chain does."""
import csv, glob, sys, numpy as np
from scipy.spatial.transform import Rotation as Rot
def skew(v): return np.array([[0,-v[2],v[1]],[v[2],0,-v[0]],[-v[1],v[0],0]])
def pose(b, pre=''):
    q=[float(b[pre+k]) for k in ('qx','qy','qz','qw')]; t=np.array([float(b[pre+k]) for k in ('tx','ty','tz')])
    return Rot.from_quat(q).as_matrix(), t
def cov(b):
    P=np.zeros((6,6)); k=0
    vals=[float(b['c%d%d'%(i,j)]) for i in range(1,7) for j in range(i,7)]
    for i in range(6):
        for j in range(i,6):
            P[i,j]=P[j,i]=vals[k]; k+=1
    return P
def minus(Ra,ta,Rb,tb): return np.concatenate([ta-tb, Rot.from_matrix(Rb.T@Ra).as_rotvec()])
res={}
for r in sorted(glob.glob(sys.argv[1]+'/runs/run_*')):
    B=list(csv.DictReader(open(r+'/global_base_frames.csv')))
    for k in range(1,len(B)):
        b,p=B[k],B[int(B[k]['parent'])]
        Rg,tg=pose(p); Rn,tn=pose(b)
        Rgt,tgt=pose(p,'true_'); Rnt,tnt=pose(b,'true_')
        Rbc=Rg.T@Rn; tbc=Rg.T@(tn-tg)
        Jb=np.eye(6); Jb[:3,3:]=-Rg@skew(tbc); Jb[3:,3:]=Rbc.T
        Jr=np.eye(6); Jr[:3,:3]=Rg
        Pg=cov(p) if k>1 or int(b['parent'])>0 else np.zeros((6,6))
        Prel=np.linalg.inv(Jr)@(cov(b)-Jb@Pg@Jb.T)@np.linalg.inv(Jr).T
        Rbct=Rgt.T@Rnt; tbct=Rgt.T@(tnt-tgt)
        e=minus(Rbct,tbct,Rbc,tbc)
        n=e@np.linalg.solve(Prel,e)
        res.setdefault(k,[]).append((n, e[:3]@np.linalg.solve(Prel[:3,:3],e[:3]), np.linalg.norm(tbct)))
for k,v in sorted(res.items()):
    a=np.array(v)
    print(k, len(v), 'rel pose ANEES %.2f  pos-only %.2f  |t_rel| %.2f m' % (a[:,0].mean(), a[:,1].mean(), a[:,2].mean()))
