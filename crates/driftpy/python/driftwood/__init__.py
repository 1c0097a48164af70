"""driftwood — shallow-water flow on boundary-fitted grids with DEM driftwood logs
(Shimizu & Osada 2008), from Python.

The physics lives in the Rust core (``driftcore``); this package is a thin layer over it:

>>> import driftwood as dw
>>> scene = dw.Scene("scenes/meander_channel.toml").with_override("time.end_s", 60.0)
>>> sim = dw.Simulation(scene)          # validates the scene, runs its spin-up
>>> sim.run(progress=True)              # GIL released; Ctrl-C raises KeyboardInterrupt
>>> sim.h.shape == (sim.grid.ni, sim.grid.nj)   # depth [m] per cell

Units are SI throughout (m, s, m/s, m², m³/s). Cell arrays have shape (ni, nj), node arrays
(ni+1, nj+1); i runs downstream, j from the left bank to the right bank. Every error is a
``DriftwoodError``; see its subclasses.
"""

from ._core import (
    ArgumentError,
    DriftwoodError,
    DriftwoodLogError,
    Grid,
    GridError,
    InputError,
    LOG_STATES,
    NumericalError,
    Output,
    OutputError,
    Progress,
    RunInterrupted,
    RunSummary,
    Scene,
    SceneError,
    Simulation,
    __version__,
    verify,
    verify_cases,
)
from . import analytic, plot
from .output import open_output
from .ensemble import ensemble, plot_trapping_probability, trapping_probability

__all__ = [
    "ArgumentError",
    "DriftwoodError",
    "DriftwoodLogError",
    "Grid",
    "GridError",
    "InputError",
    "LOG_STATES",
    "NumericalError",
    "Output",
    "OutputError",
    "Progress",
    "RunInterrupted",
    "RunSummary",
    "Scene",
    "SceneError",
    "Simulation",
    "__version__",
    "analytic",
    "ensemble",
    "open_output",
    "plot",
    "plot_trapping_probability",
    "trapping_probability",
    "verify",
    "verify_cases",
]
