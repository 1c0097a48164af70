"""docs/ensembles.md: the probability that a single log is trapped at a pair of piers,
against log length over pier gap L/B, from many seeds a point.

    .venv/bin/python scripts/ensemble_pier_gap.py [--seeds 50] [--out docs/figures]
    .venv/bin/python scripts/ensemble_pier_gap.py --replot    # table and PNG from the runs CSV

Runs scenes/ensemble/pier_pair.toml (gap B = 4 m between the pier faces) for log lengths
L = 2 ... 8 m (L/B = 0.5 ... 2) over the seeds, on all cores; writes the runs and the
per-point table as CSV beside the PNG and prints the table as markdown.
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures")
    ap.add_argument("--ratios", type=float, nargs="+", default=[0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    ap.add_argument("--replot", action="store_true", help="no runs: redraw from the runs CSV in --out")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    runs_csv = args.out / "ensemble_pier_gap_runs.csv"
    started = time.perf_counter()
    if args.replot:
        import pandas as pd

        runs = pd.read_csv(runs_csv)
        runs.attrs["parameters"] = [LENGTH]
        args.seeds = int(runs.groupby(LENGTH).size().min())
    else:
        runs = dw.ensemble(SCENE, seeds=args.seeds, sweep={LENGTH: [r * GAP_M for r in args.ratios]})
        runs.to_csv(runs_csv, index=False)
    wall = time.perf_counter() - started
    p = dw.trapping_probability(runs)
    p.insert(0, "L/B", p[LENGTH] / GAP_M)
    p.to_csv(args.out / "ensemble_pier_gap.csv", index=False)
    dw.plot_trapping_probability(
        p,
        x="L/B",
        path=args.out / "ensemble_pier_gap.png",
        x_label="log length / pier gap  L/B",
        title=f"One log at two piers {GAP_M:g} m apart: P(trapped), {args.seeds} seeds a point, 95 % Wilson",
    )
    print(
        f"{len(runs)} runs, {runs['error'].notna().sum()} failed, "
        + ("" if args.replot else f"{wall:.0f} s wall in all, ")
        + f"{runs['wall_s'].sum():.0f} s of run wall times (spin-ups shared per point)"
    )
    print("| L/B | L [m] | runs | trapped | P(trapped) | 95 % interval | mean wall per run [s] |")
    print("|---|---|---|---|---|---|---|")
    for _, r in p.iterrows():
        print(
            f"| {r['L/B']:.2f} | {r[LENGTH]:.1f} | {r['runs']:.0f} | {r['logs_trapped']:.0f} | "
            f"{r['trap_probability']:.2f} | {r['ci_low']:.2f} – {r['ci_high']:.2f} | {r['wall_s_mean']:.1f} |"
        )


if __name__ == "__main__":
    main()
