"""docs/ensembles.md: the probability that a single log is trapped at a pair of piers,
against log length over pier gap L/B, from many seeds a point.

    .venv/bin/python scripts/ensemble_pier_gap.py [--seeds 50] [--out docs/figures]
    .venv/bin/python scripts/ensemble_pier_gap.py --replot    # table and PNG from the runs CSV
    # resolved piers and the default forces, at two Froude numbers, beside the drag-pier curve:
    .venv/bin/python scripts/ensemble_pier_gap.py --scene scenes/ensemble/pier_pair_resolved.toml \
        --slopes 0.005 0.001 --seeds 30 --ratios 0.5 1 1.25 1.5 2 \
        --name ensemble_pier_gap_resolved --beside docs/figures/ensemble_pier_gap.csv

Runs a pier-pair scene (default scenes/ensemble/pier_pair.toml; gap B = 4 m between the pier
faces) for log lengths L = B x ratio (default L/B = 0.5 ... 2) over the seeds, and over the bed
slopes given (one Froude number each; default the scene's), on all cores; writes the runs and
the per-point table as CSV beside the PNG (NAME_runs.csv, NAME.csv, NAME.png) and prints the
table as markdown. --beside draws the curve of another per-point table (an earlier study) on
the same axes, dashed.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import driftwood as dw

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "scenes" / "ensemble" / "pier_pair.toml"
GAP_M = 4.0
LENGTH = "driftwood.classes[0].length_m"
SLOPE = "bed.slope"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    ap.add_argument("--ratios", type=float, nargs="+", default=[0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    ap.add_argument("--replot", action="store_true", help="no runs: redraw from the runs CSV in --out")
    ap.add_argument("--scene", type=Path, default=SCENE)
    ap.add_argument("--slopes", type=float, nargs="+", help="bed slopes to sweep (default: the scene's)")
    ap.add_argument("--name", default="ensemble_pier_gap", help="file name stem of the outputs")
    ap.add_argument("--beside", type=Path, help="a per-point CSV of an earlier study, drawn dashed")
    ap.add_argument("--beside-label", help="its legend entry (default: its file name)")
    ap.add_argument("--label", help="the legend entry of this study's curve (one bed slope)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    runs_csv = args.out / f"{args.name}_runs.csv"
    params = [LENGTH] + ([SLOPE] if args.slopes else [])
    started = time.perf_counter()
    if args.replot:
        import pandas as pd

        runs = pd.read_csv(runs_csv)
        params = [c for c in params if c in runs.columns]
        runs.attrs["parameters"] = params
        args.seeds = int(runs.groupby(params).size().min())
    else:
        sweep = {LENGTH: [r * GAP_M for r in args.ratios]}
        if args.slopes:
            sweep[SLOPE] = args.slopes
        runs = dw.ensemble(args.scene, seeds=args.seeds, sweep=sweep)
        runs.to_csv(runs_csv, index=False)
    wall = time.perf_counter() - started
    p = dw.trapping_probability(runs)
    p.insert(0, "L/B", p[LENGTH] / GAP_M)
    p.to_csv(args.out / f"{args.name}.csv", index=False)
    ax = None
    if args.beside is not None:
        import matplotlib.pyplot as plt
        import pandas as pd

        old = pd.read_csv(args.beside).sort_values("L/B")
        ax = plt.figure(figsize=(7, 4.5)).add_subplot()
        err = [old["trap_probability"] - old["ci_low"], old["ci_high"] - old["trap_probability"]]
        ax.errorbar(old["L/B"], old["trap_probability"], yerr=err, ls="--", marker="s", capsize=3,
                    color="0.5", label=args.beside_label or args.beside.stem)
    ax = dw.plot_trapping_probability(
        p,
        x="L/B",
        ax=ax,
        x_label="log length / pier gap  L/B",
        title=f"One log at two piers {GAP_M:g} m apart: P(trapped), {args.seeds} seeds a point, 95 % Wilson",
    )
    if args.label and not args.slopes:
        handles, labels = ax.get_legend_handles_labels()
        labels[-1] = args.label
        ax.legend(handles, labels, fontsize=8)
    elif args.beside is not None or args.slopes:
        ax.legend(fontsize=8)
    ax.figure.savefig(args.out / f"{args.name}.png", dpi=150)
    print(
        f"{len(runs)} runs, {runs['error'].notna().sum()} failed, "
        + ("" if args.replot else f"{wall:.0f} s wall in all, ")
        + f"{runs['wall_s'].sum():.0f} s of run wall times (spin-ups shared per point)"
    )
    slope_col = "| bed slope " if SLOPE in p.columns else ""
    print(f"{slope_col}| L/B | L [m] | runs | trapped | P(trapped) | 95 % interval | mean wall per run [s] |")
    print("|---" * (7 + bool(slope_col)) + "|")
    for _, r in p.iterrows():
        slope = f"| {r[SLOPE]:g} " if slope_col else ""
        print(
            f"{slope}| {r['L/B']:.2f} | {r[LENGTH]:.1f} | {r['runs']:.0f} | {r['logs_trapped']:.0f} | "
            f"{r['trap_probability']:.2f} | {r['ci_low']:.2f} – {r['ci_high']:.2f} | {r['wall_s_mean']:.1f} |"
        )


if __name__ == "__main__":
    main()
