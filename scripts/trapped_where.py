"""Where the trapped logs are along the channel: s of each trapped log's centre (nearest cell
row; s from the centreline of cell centroids), at the last saved log step."""
import sys
import h5py
import numpy as np

path = sys.argv[1]
with h5py.File(path, "r", locking=False) as f:
    xc, yc = f["grid/x_c"][()], f["grid/y_c"][()]
    ni, nj = xc.shape
    t = f["logs/time"][()]
    k = len(t) - 1
    X, Y, S = f["logs/x"][k], f["logs/y"][k], f["logs/state"][k]
cx, cy = xc.mean(axis=1), yc.mean(axis=1)
s_row = np.r_[0, np.cumsum(np.hypot(np.diff(cx), np.diff(cy)))]  # s of each row centre from row 0
pts = np.c_[xc.ravel(), yc.ravel()]
tr = S == 2
p = np.c_[X[tr], Y[tr]]
c = ((p[:, None, :] - pts[None, :, :]) ** 2).sum(-1).argmin(1)
i, j = c // nj, c % nj
s = s_row[i] + (s_row[1] - s_row[0]) / 2
print(f"t = {t[k]} s: {tr.sum()} trapped; s of trapped logs: " + ", ".join(f"{v:.0f}" for v in np.sort(s)))
for lo, hi in [(0, 350), (350, 400), (400, 450), (450, 550), (550, 740), (740, 1e9)]:
    print(f"  s in [{lo}, {hi}): {((s >= lo) & (s < hi)).sum()}")
