"""docs/paper.md: which of the choices Shimizu & Osada (2008) leave open move the ratio of the
accumulation rates of branched and plain logs (their Fig. 7: about 4).

    .venv/bin/python scripts/paper_factors.py [--seeds 10] [--scale reduced|full] [--factors A B ...]
    .venv/bin/python scripts/paper_factors.py --replot     # the table again from the runs CSV
    .venv/bin/python scripts/paper_factors.py --resume     # run the levels not yet in the runs CSV

Runs the straight paper scenes with branched and with plain logs
(`scenes/paper/straight_piers_{branches,no_branches}.toml`) over the seeds at the paper's
choices (the baseline, as the scenes set them) and with one factor changed at a time (a main-
effects design), on all cores. `reduced` is the scene of `tests/paper_scenes.rs` (300 m on a
60 x 10 grid, piers at s = 150 m, 40 logs over s = 40 ... 120 m, 50 s); `full` is the paper's
(600 m, 100 logs, 180 s). Per level it prints the mean accumulation rate of each kind with its
standard deviation and the ratio of the means with a 95 % bootstrap interval over the seeds,
and writes the runs to OUT/paper_factors_runs.csv, the table to OUT/paper_factors.csv and the
ratios with their intervals to OUT/paper_factors.png.
"""

from __future__ import annotations

import argparse
import time
import tomllib
from pathlib import Path

import numpy as np

import driftwood as dw

ROOT = Path(__file__).resolve().parents[1]
SCENES = {
    "branched": ROOT / "scenes" / "paper" / "straight_piers_branches.toml",
    "plain": ROOT / "scenes" / "paper" / "straight_piers_no_branches.toml",
}
CLASS = {"branched": "branched", "plain": "stem"}

# tests/common::reduced_straight with 40 logs over s = 40 ... 120 m for 50 s (the seeds test of
# tests/paper_scenes.rs).
REDUCED = {
    # the piers first: every override is checked as it is made, and they must lie in the
    # shorter channel
    **{f"piers[{k}].s_m": 150.0 for k in range(4)},
    "grid.length_m": 300.0,
    "grid.cells_along": 60,
    "grid.cells_across": 10,
    "driftwood.supply[0].count": 40,
    "driftwood.supply[0].s_from_m": 40.0,
    "driftwood.supply[0].s_to_m": 120.0,
    "time.end_s": 50.0,
    "output.interval_s": 10.0,
}


def factors(scale: str, kind: str) -> dict[str, dict[str, object]]:
    """Each factor's changed level as scene overrides (the baseline is the scene itself)."""
    n_logs, s_lo, s_hi, end = (40, 40.0, 120.0, 50.0) if scale == "reduced" else (100, 10.0, 160.0, 180.0)
    mid = 0.5 * (s_lo + s_hi)
    return {
        # the logs arrive one by one over the first 60 % of the run, from the upstream end of
        # the region, instead of all at t = 0 over the region
        "supply at a rate": {
            "driftwood.supply": [
                {
                    "class": CLASS[kind],
                    "rate_per_s": n_logs / (0.6 * end),
                    "from_s": 0.0,
                    "until_s": 0.6 * end,
                    "s_from_m": s_lo,
                    "s_to_m": s_lo + 0.2 * (s_hi - s_lo),
                    "n_from_m": -22.0,
                    "n_to_m": 22.0,
                }
            ]
        },
        "oriented along the flow": {"driftwood.supply[0].orientation": "along_flow"},
        # a compact lump: 30 m of the 44 m the region spans across and 70 % of its length,
        # around the centreline (the logs do not fit in much less: 32 of the reduced scene's
        # 40 in a third of the width and half of the length, 90 of 100 in 24 m and 60 %)
        "a compact lump": {
            "driftwood.supply[0].n_from_m": -15.0,
            "driftwood.supply[0].n_to_m": 15.0,
            "driftwood.supply[0].s_from_m": mid - 0.35 * (s_hi - s_lo),
            "driftwood.supply[0].s_to_m": mid + 0.35 * (s_hi - s_lo),
        },
        # the four piers (1 m x 5 m) resolved: solid cells with slip walls on a grid clustered to
        # 0.5 m cells around them (two across each pier, ten along), instead of drag terms in
        # the paper's 5 m x 2.5 m cells
        "resolved piers": {
            "grid.cells_along": 100 if scale == "reduced" else 150,
            "grid.cells_across": 60,
            "grid.cluster_along": {
                "stations_m": [150.0 if scale == "reduced" else 400.0],
                "cell_m": 0.5,
                "growth": 1.2,
                "uniform_m": 3.0,
            },
            "grid.cluster_across": {
                "stations_m": [-15.0, -5.0, 5.0, 15.0],
                "cell_m": 0.5,
                "growth": 1.2,
                "uniform_m": 0.5,
            },
            **{f"piers[{k}].model": "resolved" for k in range(4)},
        },
        "cylinder (normal/axial) drag": {"dem.drag": "normal_axial"},
        "water-surface-slope force": {"dem.surface_slope_force": True},
        "Manning n 0.03": {"flow.manning_n": 0.03},
        "contact friction 0.2": {"dem.friction": 0.2},
        "restitution 0.2": {"dem.restitution": 0.2},
    }


def ratio_interval(a: np.ndarray, b: np.ndarray, rng: np.random.Generator, n: int = 4000):
    """mean(a) / mean(b) and its 95 % percentile bootstrap interval (seeds resampled)."""
    ra = rng.choice(a, size=(n, a.size)).mean(axis=1)
    rb = rng.choice(b, size=(n, b.size)).mean(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = ra / rb
    lo, hi = np.nanpercentile(r, [2.5, 97.5])
    return a.mean() / b.mean(), lo, hi


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--scale", choices=["reduced", "full"], default="reduced")
    ap.add_argument("--factors", nargs="+", help="factor names to run (default: all)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="an override for every run, TOML value (e.g. time.end_s=20)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    ap.add_argument("--replot", action="store_true")
    ap.add_argument("--resume", action="store_true",
                    help="keep the levels already in OUT/paper_factors_runs.csv, run the rest")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    runs_csv = args.out / "paper_factors_runs.csv"
    import pandas as pd

    started = time.perf_counter()
    if args.replot:
        runs = pd.read_csv(runs_csv)
    else:
        common = dict(REDUCED) if args.scale == "reduced" else {}
        for kv in args.set:
            key, _, value = kv.partition("=")
            common[key] = tomllib.loads(f"v = {value}")["v"]
        # Every level's scenes are built (and so checked) before the first run; the levels
        # run in order, both kinds each, and the runs CSV is written after each (with
        # --resume, the levels already in it are kept and not run again).
        jobs = []
        for kind, scene in SCENES.items():
            levels = {"baseline (the paper's choices)": {}}
            levels.update(factors(args.scale, kind))
            if args.factors:
                levels = {k: v for k, v in levels.items() if k.startswith("baseline") or k in args.factors}
            for order, (level, overrides) in enumerate(levels.items()):
                s = dw.Scene(scene)
                for key, value in {**common, **overrides}.items():
                    s = s.with_override(key, value)
                s.validate()
                jobs.append((order, kind, level, s))
        jobs.sort(key=lambda j: j[0])
        frames = []
        if args.resume and runs_csv.exists():
            frames.append(pd.read_csv(runs_csv))
        done = {(k, lv) for f in frames for k, lv in zip(f["kind"], f["level"])}
        for _, kind, level, s in jobs:
            if (kind, level) in done:
                continue
            r = dw.ensemble(s, seeds=args.seeds)
            r.insert(0, "level", level)
            r.insert(0, "kind", kind)
            frames.append(r)
            pd.concat(frames, ignore_index=True).to_csv(runs_csv, index=False)
            print(f"{kind:8s} {level:34s} acc {r['accumulation_rate'].mean():.3f} "
                  f"({r['error'].notna().sum()} failed)", flush=True)
        runs = pd.concat(frames, ignore_index=True)
    rng = np.random.default_rng(1)
    rows = []
    for level, g in runs.groupby("level", sort=False):
        a = g[g["kind"] == "branched"]["accumulation_rate"].dropna().to_numpy()
        b = g[g["kind"] == "plain"]["accumulation_rate"].dropna().to_numpy()
        if a.size == 0 or b.size == 0:
            continue
        r, lo, hi = ratio_interval(a, b, rng)
        rows.append({
            "level": level, "seeds": min(a.size, b.size),
            "branched_mean": a.mean(), "branched_sd": a.std(ddof=1) if a.size > 1 else np.nan,
            "plain_mean": b.mean(), "plain_sd": b.std(ddof=1) if b.size > 1 else np.nan,
            "ratio": r, "ratio_lo": lo, "ratio_hi": hi,
        })
    table = pd.DataFrame(rows)
    table.to_csv(args.out / "paper_factors.csv", index=False)
    print(f"{len(runs)} runs, {runs['error'].notna().sum()} failed"
          + ("" if args.replot else f", {time.perf_counter() - started:.0f} s wall"))
    plot(table, args.out / "paper_factors.png", args.scale)
    print("| level | seeds | branched | plain | ratio | 95 % interval |")
    print("|---|---|---|---|---|---|")
    for _, t in table.iterrows():
        print(f"| {t['level']} | {t['seeds']} | {t['branched_mean']:.3f} ± {t['branched_sd']:.3f} | "
              f"{t['plain_mean']:.3f} ± {t['plain_sd']:.3f} | {t['ratio']:.2f} | "
              f"{t['ratio_lo']:.2f} – {t['ratio_hi']:.2f} |")


def plot(table, path: Path, scale: str) -> None:
    """The ratio of each level with its bootstrap interval, against the paper's 4 and 1."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8.0, 0.45 * len(table) + 1.4))
    y = np.arange(len(table))[::-1]
    r = table["ratio"].to_numpy()
    ax.errorbar(r, y, xerr=[r - table["ratio_lo"].to_numpy(), table["ratio_hi"].to_numpy() - r],
                fmt="o", color="k", capsize=3)
    ax.axvline(4.0, color="tab:red", ls="--", label="the paper (Fig. 7): about 4")
    ax.axvline(1.0, color="0.6", ls=":", label="no difference")
    ax.set_yticks(y, table["level"])
    ax.set_xlabel("accumulation rate branched / plain, 95 % bootstrap interval")
    ax.set_title(f"straight paper scene ({scale}), {int(table['seeds'].min())} seeds a level and kind",
                 fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
