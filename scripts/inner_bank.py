"""Where the logs are across a meander (docs/paper.md, the paper's Fig. 3 lump along the inner
bank), per saved time of each run:

- `inner`: the fraction of the floating logs in bends that are in the inner half of the channel
  (the half towards the centre of curvature of the local bend);
- `lead`: the mean lateral position of the leading fifth of the floating logs (the fifth
  furthest downstream), counted only while in a bend: +1 at the inner bank, 0 on the
  centreline, -1 at the outer bank (from the nearest cell centre of each log).

    .venv/bin/python scripts/inner_bank.py RUN.h5 [RUN2.h5 ...] [--label A --label B] [-o FIG.png]

Prints one line per saved time and run, and a summary per run (the mean of `lead` over the
saved times at which at least five of the leading logs are in bends, and where the fastest
column of the depth-averaged flow at t = 0 lies across the bend entries, where the curvature
grows downstream, and the exits); with -o draws `lead` against time for every run.
"""

from __future__ import annotations

import argparse

import h5py
import numpy as np


def lateral(path: str):
    """(times, inner fraction, leading-fifth lateral position, logs counted) of one run."""
    with h5py.File(path, "r", locking=False) as f:
        xc, yc = f["grid/x_c"][()], f["grid/y_c"][()]
        t = f["logs/time"][()]
        X, Y, S = f["logs/x"][()], f["logs/y"][()], f["logs/state"][()]
    ni, nj = xc.shape
    cx, cy = xc.mean(axis=1), yc.mean(axis=1)
    tx, ty = np.gradient(cx), np.gradient(cy)
    curv = tx * np.gradient(ty) - ty * np.gradient(tx)  # > 0: bend to the left
    pts = np.c_[xc.ravel(), yc.ravel()]
    out = []
    for k in range(len(t)):
        live = S[k] == 0
        if live.sum() < 5:
            continue
        p = np.c_[X[k, live], Y[k, live]]
        c = ((p[:, None, :] - pts[None, :, :]) ** 2).sum(-1).argmin(1)
        i, j = c // nj, c % nj
        # j = 0 is the left bank: eta_left = +1 there, -1 at the right bank
        eta_left = 1.0 - 2.0 * (j + 0.5) / nj
        bent = np.abs(curv[i]) > 0.05 * np.abs(curv).max()
        eta_inner = np.where(curv[i] > 0, eta_left, -eta_left)
        inner = (eta_inner[bent] > 0).mean() if bent.any() else np.nan
        lead = np.argsort(i)[-max(1, live.sum() // 5):]
        lead = lead[bent[lead]]
        eta = eta_inner[lead].mean() if lead.size >= 5 else np.nan
        out.append((t[k], inner, eta, live.sum(), lead.size))
    return out


def fastest_column(path: str):
    """Mean lateral position (+1 inner bank) of the fastest cell of each row in the bend
    entries and in the bend exits, from the first saved flow."""
    with h5py.File(path, "r", locking=False) as f:
        xc, yc = f["grid/x_c"][()], f["grid/y_c"][()]
        speed = np.hypot(f["flow/u"][0], f["flow/v"][0])
    nj = xc.shape[1]
    cx, cy = xc.mean(axis=1), yc.mean(axis=1)
    tx, ty = np.gradient(cx), np.gradient(cy)
    curv = tx * np.gradient(ty) - ty * np.gradient(tx)
    bent = np.abs(curv) > 0.05 * np.abs(curv).max()
    eta_left = 1.0 - 2.0 * (np.arange(nj) + 0.5) / nj
    jmax = speed.argmax(axis=1)
    eta = np.where(curv > 0, eta_left[jmax], -eta_left[jmax])
    grows = np.gradient(np.abs(curv)) > 0
    excess = (speed.max(axis=1) / speed.mean(axis=1) - 1.0)[bent].mean()
    return eta[bent & grows].mean(), eta[bent & ~grows].mean(), excess


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--label", action="append", default=[])
    ap.add_argument("-o", "--output")
    a = ap.parse_args()
    labels = a.label + a.runs[len(a.label):]
    series = {}
    for path, label in zip(a.runs, labels):
        rows = lateral(path)
        series[label] = rows
        for t, inner, eta, n, nl in rows:
            print(f"{label}: t = {t:6.1f} s: {n:3d} floating, inner half {inner:.2f}, "
                  f"leading fifth {eta:+.2f} ({nl} in bends)")
    for label, rows in series.items():
        eta = np.array([r[2] for r in rows], dtype=float)
        eta = eta[np.isfinite(eta)]
        if eta.size:
            print(f"{label}: leading fifth in bends, mean lateral position {eta.mean():+.2f} "
                  f"(sd {eta.std(ddof=1) if eta.size > 1 else np.nan:.2f} over {eta.size} saved times; "
                  "+1 inner bank, -1 outer bank)")
    entry, exit_, excess = fastest_column(a.runs[0])
    print(f"{labels[0]}: the fastest column of the flow at t = 0 lies at {entry:+.2f} in the bend "
          f"entries and {exit_:+.2f} in the exits (its speed {100 * excess:.1f} % above the row's mean)")
    if a.output:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.5))
        for label, rows in series.items():
            ax.plot([r[0] for r in rows], [r[2] for r in rows], marker="o", ms=3, label=label)
        ax.axhline(0.0, color="0.6", lw=0.8)
        ax.set_ylim(-1, 1)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("leading fifth across the bend\n(+1 inner bank, -1 outer)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.output, dpi=120)


if __name__ == "__main__":
    main()
