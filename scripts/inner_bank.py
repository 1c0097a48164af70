"""Where the logs are across a meander: fraction of the floating logs in the inner half of
the channel (the half towards the centre of curvature of the local bend), per saved time."""
import sys
import h5py
import numpy as np

path = sys.argv[1]
with h5py.File(path, "r", locking=False) as f:
    xc, yc = f["grid/x_c"][()], f["grid/y_c"][()]
    ni, nj = xc.shape
    t = f["logs/time"][()]
    X, Y, S = f["logs/x"][()], f["logs/y"][()], f["logs/state"][()]
cx, cy = xc.mean(axis=1), yc.mean(axis=1)
tx, ty = np.gradient(cx), np.gradient(cy)
curv = tx * np.gradient(ty) - ty * np.gradient(tx)  # > 0: bend to the left
pts = np.c_[xc.ravel(), yc.ravel()]
for k in range(len(t)):
    live = S[k] == 0
    if not live.any():
        continue
    p = np.c_[X[k, live], Y[k, live]]
    d = ((p[:, None, :] - pts[None, :, :]) ** 2).sum(-1)
    c = d.argmin(1)
    i, j = c // nj, c % nj
    left = j < nj / 2  # j = 0 is the left bank
    bent = np.abs(curv[i]) > 0.05 * np.abs(curv).max()
    inner = np.where(curv[i] > 0, left, ~left)
    if bent.sum():
        print(f"t = {t[k]:6.1f} s: {live.sum():3d} floating, {bent.sum():3d} in bends, inner half {inner[bent].mean():.2f}")
