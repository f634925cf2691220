#!/usr/bin/python3
"""Which frame are a course .npz file's velocities in?  A check from the images alone.

For every pair of consecutive frames the stereo features seen in both (disparity above 8 px)
are triangulated in the left camera, and the camera's rotation between the frames is fitted
by a 3-point RANSAC of rigid 3D-3D alignments (Kabsch) with a final fit on the inliers. The
rotation vectors so measured (camera frame) are then matched to the gyro's increments
(w dt, trapezoidal, in the file's IMU frame) by Wahba's problem: the rotation R_imu_cam that
best maps one set onto the other is the camera-to-IMU rotation the velocities imply, and the
angle between it and the file's extrinsic says whether the two agree (a few degrees: this
crude visual odometry's accuracy) or differ by a change of axes (about 180 degrees).

Also printed: the sign test of the image flow (a left turn, w_z > 0 in a forward-left-up frame,
moves the image to the right: median du against w_z dt fx has slope +1), and the mean gyro
residual after the fitted rotation (a constant bias, rad/s, within this method's own error:
0027.npz shows about 0.005 rad/s).

  /usr/bin/python3 tools/analysis/vislam_axes.py ../shared/external/vislam/03.npz
"""
import sys

import numpy as np


def rotvec(R):
    """The rotation vector of a rotation matrix (angle below pi)."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    a = np.arccos(c)
    if a < 1e-12:
        return np.zeros(3)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w * a / (2.0 * np.sin(a))


def kabsch(A, B):
    """R, t with B = R A + t in least squares (3 x n point sets)."""
    ca, cb = A.mean(1, keepdims=True), B.mean(1, keepdims=True)
    U, _, Vt = np.linalg.svd((A - ca) @ (B - cb).T)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    R = Vt.T @ D @ U.T
    return R, cb - R @ ca


def wahba(X, Y):
    """The rotation R minimising sum |Y_i - R X_i|^2 (rows are vectors)."""
    U, _, Vt = np.linalg.svd(X.T @ Y)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T))])
    return Vt.T @ D @ U.T


def main(path):
    d = np.load(path)
    F, K, b, t = d["features"], d["K"], float(d["b"]), d["time_stamps"].ravel()
    if "angular_velocity" in d.files:
        w, E, gen = d["angular_velocity"], d["imu_T_cam"], "imu_T_cam"
    else:
        w, E, gen = d["rotational_velocity"], np.linalg.inv(d["cam_T_imu"]), "cam_T_imu (inverted as rigid)"
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    rng = np.random.default_rng(0)

    def triangulate(z):
        Z = fx * b / (z[0] - z[2])
        return np.vstack([(z[0] - cx) * Z / fx, (z[1] - cy) * Z / fy, Z])

    T = F.shape[2]
    rv, frames, du = [], [], []
    for k in range(1, T):
        a, c = F[:, :, k - 1], F[:, :, k]
        m = (a[0] >= 0) & (c[0] >= 0) & ((a[0] - a[2]) > 8) & ((c[0] - c[2]) > 8)
        if m.sum() < 8:
            continue
        A, B = triangulate(a[:, m]), triangulate(c[:, m])
        best = None
        for _ in range(200):
            s = rng.choice(A.shape[1], 3, replace=False)
            R, tt = kabsch(A[:, s], B[:, s])
            inl = np.linalg.norm(B - (R @ A + tt), axis=0) / np.maximum(B[2], 1.0) < 0.02
            if best is None or inl.sum() > best.sum():
                best = inl
        if best.sum() < 6:
            continue
        R, _ = kabsch(A[:, best], B[:, best])
        rv.append(rotvec(R.T))  # camera k-1 -> k, in camera k-1
        frames.append(k)
        du.append(np.median(c[0, m] - a[0, m]))
    rv, frames, du = np.array(rv), np.array(frames), np.array(du)
    dt = t[frames] - t[frames - 1]
    wd = (0.5 * (w[:, frames - 1] + w[:, frames]) * dt).T
    R_fit = wahba(rv, wd)
    R_file = E[:3, :3]
    angle = np.degrees(np.linalg.norm(rotvec(R_file.T @ R_fit)))
    flip = np.diag([1.0, -1.0, -1.0])
    angle_flip = np.degrees(np.linalg.norm(rotvec((flip @ R_file).T @ R_fit)))
    slope = np.polyfit(wd[:, 2] * fx, du, 1)[0]
    print(f"{path}: extrinsic {gen}; {len(frames)} frame pairs with visual rotation")
    print("R_imu_cam implied by the gyro and the images:\n", np.round(R_fit, 4))
    print("R_imu_cam of the file:\n", np.round(R_file, 4))
    print(f"angle between them: {angle:.2f} deg; with the file's IMU y and z negated: {angle_flip:.2f} deg")
    print(f"image flow: median du against w_z dt fx, slope {slope:+.3f} (+1: w_z is about up, a FLU frame; -1: about down)")
    res = wd - rv @ R_fit.T
    print("mean gyro residual after the fitted rotation [rad/s]:", np.round(res.mean(0) / dt.mean(), 5))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: vislam_axes.py FILE.npz")
    main(sys.argv[1])
