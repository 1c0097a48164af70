"""The paper's meandering channel with four bridge piers (Shimizu & Osada 2008, Fig. 3),
shortened to run in under a minute: 30 logs, 40 s after the spin-up, no reference run.

    python examples/meander_piers.py [OUT_DIR]

Runs from any directory: the scene is found next to this file (../scenes), and the output
(meander_piers.h5, meander_piers.png) goes to OUT_DIR (default: the current directory).
Needs the package and matplotlib: pip install ./crates/driftpy matplotlib
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt  # noqa: E402

import driftwood as dw  # noqa: E402

SCENE = Path(__file__).resolve().parent.parent / "scenes" / "paper" / "meander_piers.toml"


def main(out_dir: Path) -> None:
    scene = dw.Scene(SCENE).with_overrides(
        {
            "time.end_s": 40.0,
            "driftwood.supply[0].count": 30,
            "output.backwater_reference": False,
        }
    )
    sim = dw.Simulation(scene)  # validates the scene, spins the flow up (about 380 s simulated)
    out_dir.mkdir(parents=True, exist_ok=True)
    with sim.output(out_dir / "meander_piers.h5"):  # complete and closed when the block ends
        sim.run(progress=True)
    print(sim.summary())

    fig, ax = plt.subplots(figsize=(12, 3.5), layout="constrained")
    dw.plot.plan_view(sim, "speed", ax=ax)  # speed, the 4 piers, the logs by state
    fig.savefig(out_dir / "meander_piers.png", dpi=120)
    print(f"wrote {out_dir / 'meander_piers.h5'} and {out_dir / 'meander_piers.png'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path.cwd())
