"""Type stubs of the compiled module ``driftwood._core`` (crates/driftpy/src).

Units are SI. Cell arrays have shape (ni, nj), node arrays (ni+1, nj+1); i runs downstream,
j from the left bank to the right bank. Every array returned is read-only.
"""

from __future__ import annotations

import os
import pathlib
from collections.abc import Callable, Mapping
from typing import Any, Literal, final, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "LOG_STATES",
    "Scene",
    "Grid",
    "Simulation",
    "Progress",
    "Output",
    "RunSummary",
    "DriftwoodError",
    "SceneError",
    "InputError",
    "GridError",
    "NumericalError",
    "DriftwoodLogError",
    "OutputError",
    "ArgumentError",
    "RunInterrupted",
    "stoker",
    "ritter",
    "ritter_front",
    "bump_bed",
    "subcritical_bump",
    "transcritical_bump_shock",
    "critical_depth",
    "normal_depth_rectangular",
    "lake_at_rest_depth",
    "norms",
    "observed_order",
    "TranscriticalBump",
    "MacDonald",
    "ThackerPlanar",
    "verify",
    "verify_cases",
    "ENSEMBLE_COLUMNS",
    "run_ensemble",
    "check_ensemble",
    "wilson_interval",
]

__version__: str
LOG_STATES: tuple[str, str, str, str, str]
"""Names of the values of ``Simulation.log_state``: floating, grounded, trapped, passed,
not_supplied (index = value)."""

_Path = str | os.PathLike[str]
_F2 = np.ndarray[tuple[int, int], np.dtype[np.float64]]
_F1 = np.ndarray[tuple[int], np.dtype[np.float64]]
_ArrayLike = npt.ArrayLike
_FloatOrArray = float | npt.NDArray[np.float64]

# ---- errors ------------------------------------------------------------------------------

class DriftwoodError(Exception):
    """Base class of every error raised by driftwood."""

    message: str

class SceneError(DriftwoodError):
    """A scene does not parse, has an unknown key, or a value that is not allowed. ``key``,
    ``value`` and ``allowed`` are None only for text that is not TOML; ``allowed`` names the
    nearest key or kind for a misspelt one ("did you mean `grid.cells_across`?")."""

    file: str
    line: int | None
    key: str | None
    value: str | None
    allowed: str | None

class InputError(DriftwoodError):
    path: str

class GridError(DriftwoodError):
    cell: tuple[int, int]

class NumericalError(DriftwoodError):
    time: float
    cell: tuple[int, int]

class DriftwoodLogError(DriftwoodError):
    time: float
    log: int

class OutputError(DriftwoodError):
    path: str

class ArgumentError(DriftwoodError):
    name: str
    value: str
    allowed: str

class RunInterrupted(DriftwoodError):
    time: float

# ---- scenes ------------------------------------------------------------------------------

@final
class Scene:
    """A parsed scene (TOML), validated like the CLI's."""

    def __new__(cls, source: _Path | Mapping[str, Any] | Scene) -> Scene:
        """From a TOML file or a dict of sections (TOML text: ``from_toml``)."""
    @staticmethod
    def from_file(path: _Path) -> Scene: ...
    @staticmethod
    def from_toml(text: str, name: str = "<string>", base_dir: _Path | None = None) -> Scene: ...
    @staticmethod
    def from_dict(d: Mapping[str, Any], base_dir: _Path | None = None, name: str = "<dict>") -> Scene: ...
    def with_override(self, key: str, value: Any) -> Scene:
        """A copy with one dotted key set (the CLI's ``--set``), validated."""
    def with_overrides(self, overrides: Mapping[str, Any]) -> Scene: ...
    def validate(self) -> None:
        """Every check ``Simulation(scene)`` makes that needs no flow; raises its error."""
    def with_grid(self, grid: Grid) -> Scene: ...
    def to_dict(self) -> dict[str, Any]: ...
    def __reduce__(self) -> tuple[Any, tuple[str, str, str]]: ...
    @property
    def text(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def base_dir(self) -> pathlib.Path: ...
    @property
    def title(self) -> str: ...
    @property
    def end_time(self) -> float:
        """time.end_s [s]."""
    @property
    def output_interval(self) -> float:
        """output.interval_s [s]."""

# ---- grids -------------------------------------------------------------------------------

@final
class Grid:
    """A structured boundary-fitted grid: ni × nj cells, (ni+1) × (nj+1) nodes."""

    @staticmethod
    def from_arrays(x: _ArrayLike, y: _ArrayLike, z_b: _ArrayLike) -> Grid:
        """Node x, y [m] and bed elevation z_b [m], each (ni+1, nj+1)."""
    @staticmethod
    def from_file(path: _Path) -> Grid: ...
    @staticmethod
    def from_scene(scene: Scene) -> Grid: ...
    @staticmethod
    def generate(
        kind: Literal["straight", "meander", "kinoshita"],
        *,
        bed: Mapping[str, Any] | None = None,
        **keys: Any,
    ) -> Grid: ...
    @staticmethod
    def from_banks(
        left: _ArrayLike,
        right: _ArrayLike,
        *,
        bed: Mapping[str, Any] | None = None,
        **keys: Any,
    ) -> Grid: ...
    @staticmethod
    def from_centreline(
        centreline: _ArrayLike,
        *,
        bed: Mapping[str, Any] | None = None,
        **keys: Any,
    ) -> Grid: ...
    def to_file(self, path: _Path) -> None: ...
    def locate(self, x: float, y: float) -> tuple[int, int] | None: ...
    def channel_to_world(self, s: float, n: float) -> tuple[float, float]: ...
    @property
    def ni(self) -> int: ...
    @property
    def nj(self) -> int: ...
    @property
    def shape(self) -> tuple[int, int]: ...
    @property
    def x(self) -> _F2:
        """Node x [m], (ni+1, nj+1)."""
    @property
    def y(self) -> _F2:
        """Node y [m], (ni+1, nj+1)."""
    @property
    def xc(self) -> _F2:
        """Cell centroid x [m], (ni, nj)."""
    @property
    def yc(self) -> _F2:
        """Cell centroid y [m], (ni, nj)."""
    @property
    def z_b(self) -> _F2:
        """Cell bed elevation [m], (ni, nj)."""
    @property
    def area(self) -> _F2:
        """Cell area [m²], (ni, nj)."""
    @property
    def z_nodes(self) -> _F2 | None:
        """Node bed elevation [m], (ni+1, nj+1); None for generated grids."""
    @property
    def s(self) -> _F1:
        """Centreline distance of node rows [m], (ni+1,)."""
    @property
    def n(self) -> _F1:
        """Offset of node columns [m] (+ = left), (nj+1,)."""
    @property
    def length(self) -> float:
        """Centreline length [m]."""

# ---- simulations -------------------------------------------------------------------------

@final
class Progress:
    time: float
    end_time: float
    start_time: float
    steps: int
    dt: float
    wall_time: float
    run_steps: int
    run_wall_time: float
    @property
    def fraction(self) -> float: ...
    @property
    def steps_per_s(self) -> float: ...

@final
class RunSummary:
    stopped: bool
    @property
    def cells(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def simulated_time(self) -> float: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def cell_updates_per_s(self) -> float: ...
    @property
    def mass_error(self) -> float: ...
    @property
    def saved_steps(self) -> int: ...
    @property
    def spinup(self) -> dict[str, Any] | None: ...

@final
class Output:
    """The context manager of ``Simulation.output``."""

    def __enter__(self) -> Simulation: ...
    def __exit__(self, exc_type: Any, exc_value: Any, traceback: Any) -> bool: ...

@final
class Simulation:
    """A simulation of a scene: the model, its clock and its output."""

    def __new__(cls, scene: Scene | _Path | Mapping[str, Any], threads: int | None = None) -> Simulation:
        """Validates the scene and runs its spin-up; ``threads``: threads of its parallel
        loops (None: ``RAYON_NUM_THREADS``, or one per core)."""
    def run(
        self,
        until: float | None = None,
        progress: None | bool | Callable[[Progress], bool | None] = None,
    ) -> RunSummary: ...
    def step(self, n: int = 1) -> float: ...
    @staticmethod
    def resume(scene: Scene | _Path | Mapping[str, Any], path: _Path, threads: int | None = None) -> Simulation:
        """Continues the run whose output is ``path`` from its latest checkpoint, with the
        scene it was made with (``time.end_s`` may be later); the output is open, the file
        ends bitwise as that of a run never stopped. Bad file: OutputError; another scene:
        SceneError naming the key."""
        ...
    def write_checkpoint(self) -> None: ...
    def open_output(self, path: _Path) -> None: ...
    def finish_output(self) -> None: ...
    def close_output(self) -> None:
        """Closes the output file and its CSV (readable by any program from then on)."""
    def output(self, path: _Path) -> Output:
        """``with sim.output(path): sim.run()`` — opens the output now; at the end of the
        block finishes it (unless the block raised) and closes it."""
    def diagnostics(self) -> Any:
        """The saved diagnostics rows as a pandas DataFrame indexed by ``time`` [s];
        ``df.attrs["units"]`` maps columns to units."""
    def write(self, path: _Path) -> None: ...
    def summary(self) -> RunSummary: ...
    def describe(self) -> str: ...
    def centreline_profile(self, reference: bool = False) -> tuple[_F1, _F1]: ...
    def __reduce__(self) -> Any:
        """Raises ArgumentError: pickle the scene, or resume from the output."""
    def set_log_velocity(self, log: int, vx: float, vy: float, omega: float | None = None) -> None:
        """vx, vy [m/s], omega [rad/s] (None: 0) of a supplied log."""
    @property
    def scene(self) -> Scene: ...
    @property
    def grid(self) -> Grid: ...
    @property
    def time(self) -> float:
        """Simulated time [s]."""
    @property
    def end_time(self) -> float:
        """End time [s] (settable)."""
    @end_time.setter
    def end_time(self, t: float) -> None: ...
    @property
    def steps(self) -> int: ...
    @property
    def dt(self) -> float:
        """Last flow step [s]."""
    @property
    def stable_dt(self) -> float: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def output_interval(self) -> float: ...
    @property
    def saved_steps(self) -> int: ...
    @property
    def mass_error(self) -> float: ...
    @property
    def volume(self) -> float:
        """Water volume [m³]."""
    @property
    def diagnostics_now(self) -> dict[str, float]: ...
    @property
    def diagnostics_units(self) -> dict[str, str]: ...
    @property
    def spinup(self) -> dict[str, Any] | None: ...
    @property
    def active_terms(self) -> list[str]: ...
    @property
    def piers(self) -> list[dict[str, Any]]:
        """x, y, angle, width, length, s, n (floats), model ("drag" | "resolved"), shape
        ("rectangular" | "round_nosed")."""
    @property
    def trees(self) -> list[dict[str, float]]:
        """s_from, s_to, n_from, n_to [m], stem_diameter [m], density [1/m²]."""
    @property
    def shape(self) -> tuple[int, int]: ...
    # grid arrays (as Grid)
    @property
    def x(self) -> _F2: ...
    @property
    def y(self) -> _F2: ...
    @property
    def xc(self) -> _F2: ...
    @property
    def yc(self) -> _F2: ...
    @property
    def z_b(self) -> _F2: ...
    @property
    def area(self) -> _F2: ...
    # flow fields, (ni, nj)
    @property
    def h(self) -> _F2:
        """Depth [m]."""
    @property
    def hu(self) -> _F2:
        """Discharge per unit width along x [m²/s]."""
    @property
    def hv(self) -> _F2:
        """Discharge per unit width along y [m²/s]."""
    @property
    def u(self) -> _F2:
        """Velocity along x [m/s]."""
    @property
    def v(self) -> _F2:
        """Velocity along y [m/s]."""
    @property
    def level(self) -> _F2:
        """Water-surface elevation [m]."""
    @property
    def U(self) -> _F2:
        """Contravariant velocity along i [cells/s]."""
    @property
    def V(self) -> _F2:
        """Contravariant velocity along j [cells/s]."""
    # driftwood logs
    @property
    def n_logs(self) -> int: ...
    @property
    def log_pose(self) -> _F2:
        """(n_logs, 3): x [m], y [m], θ [rad]."""
    @property
    def log_velocity(self) -> _F2:
        """(n_logs, 3): vx [m/s], vy [m/s], ω [rad/s]."""
    @property
    def log_state(self) -> np.ndarray[tuple[int], np.dtype[np.uint8]]: ...
    @property
    def log_elements(self) -> _F2:
        """(n_elements, 2) [m]."""
    @property
    def log_first_element(self) -> np.ndarray[tuple[int], np.dtype[np.uint64]]: ...
    @property
    def log_classes(self) -> list[str]: ...

# ---- analytic solutions (re-exported by driftwood.analytic) ------------------------------

@overload
def stoker(x: float, t: float, x0: float, h_left: float, h_right: float, g: float = 9.81) -> tuple[float, float]: ...
@overload
def stoker(x: _ArrayLike, t: _ArrayLike, x0: float, h_left: float, h_right: float, g: float = 9.81) -> tuple[_FloatOrArray, _FloatOrArray]: ...
@overload
def ritter(x: float, t: float, x0: float, h_left: float, g: float = 9.81) -> tuple[float, float]: ...
@overload
def ritter(x: _ArrayLike, t: _ArrayLike, x0: float, h_left: float, g: float = 9.81) -> tuple[_FloatOrArray, _FloatOrArray]: ...
def ritter_front(t: _ArrayLike, x0: float, h_left: float, g: float = 9.81) -> _FloatOrArray: ...
def bump_bed(x: _ArrayLike) -> _FloatOrArray: ...
def subcritical_bump(x: _ArrayLike, q: float, h_out: float, g: float = 9.81) -> _FloatOrArray: ...
def transcritical_bump_shock(x: _ArrayLike, q: float, h_out: float, g: float = 9.81) -> _FloatOrArray: ...
def critical_depth(q: _ArrayLike, g: float = 9.81) -> _FloatOrArray: ...
@overload
def normal_depth_rectangular(q: float, width: float, slope: float, manning_n: float, wide: bool = False) -> float: ...
@overload
def normal_depth_rectangular(q: _ArrayLike, width: _ArrayLike, slope: _ArrayLike, manning_n: _ArrayLike, wide: bool = False) -> _FloatOrArray: ...
def lake_at_rest_depth(level: _ArrayLike, z: _ArrayLike) -> _FloatOrArray: ...
def norms(numeric: _ArrayLike, exact: _ArrayLike, weights: _ArrayLike) -> tuple[float, float]: ...
def observed_order(err_coarse: float, err_fine: float, ratio: float = 2.0) -> float: ...

@final
class TranscriticalBump:
    def __new__(cls, q: float, h_out: float, g: float = 9.81) -> TranscriticalBump: ...
    def depth(self, x: _ArrayLike) -> _FloatOrArray: ...
    @property
    def jump_position(self) -> float: ...
    @property
    def jump_depths(self) -> tuple[float, float]: ...
    @property
    def upstream_head(self) -> float: ...
    @property
    def downstream_head(self) -> float: ...

@final
class MacDonald:
    def __new__(cls, length_m: float, q: float, manning_n: float, g: float = 9.81, depth_scale: float = 1.0) -> MacDonald: ...
    def depth(self, x: _ArrayLike) -> _FloatOrArray: ...
    def bed(self, x: _ArrayLike) -> _FloatOrArray: ...
    def bed_slope(self, x: _ArrayLike) -> _FloatOrArray: ...
    @property
    def downstream_depth(self) -> float: ...
    @property
    def upstream_depth(self) -> float: ...
    @property
    def length_m(self) -> float: ...
    @property
    def q(self) -> float: ...

@final
class ThackerPlanar:
    def __new__(cls, a: float = 1.0, h0: float = 0.1, eta: float = 0.5, l: float = 4.0, g: float = 9.81) -> ThackerPlanar: ...
    def state(self, x: _ArrayLike, y: _ArrayLike, t: _ArrayLike) -> tuple[_FloatOrArray, _FloatOrArray, _FloatOrArray]: ...
    def bed(self, x: _ArrayLike, y: _ArrayLike) -> _FloatOrArray: ...
    def free_surface(self, x: _ArrayLike, y: _ArrayLike, t: _ArrayLike) -> _FloatOrArray: ...
    def wet_disc(self, t: float) -> tuple[float, float, float]: ...
    @property
    def omega(self) -> float: ...
    @property
    def period(self) -> float: ...
    @property
    def volume(self) -> float: ...

def verify(quick: bool = False, cases: list[str] | None = None) -> list[dict[str, Any]]:
    """Runs the verification cases (those named, or all) at doubling resolutions; one dict per
    level: case, scheme, level, resolution, cells_or_elements, steps, wall_s, l1, linf,
    order_l1, order_linf (NaN without an order), extra (dict). Unknown name: ArgumentError."""
    ...

def verify_cases() -> list[str]: ...

def check_ensemble(scene: Scene, runs: list[tuple[int, list[tuple[str, Any]]]]) -> None: ...
def run_ensemble(
    scene: Scene,
    runs: list[tuple[int, list[tuple[str, Any]]]],
    progress: bool = False,
    threads: int | None = None,
) -> list[dict[str, Any]]:
    """Runs (seed, [(key, value), ...]) of scene in parallel; one dict per run: seed,
    accumulation_rate, logs_supplied, logs_trapped, logs_passed, backwater_rise_m,
    backwater_rise_s_m, largest_jam, simulated_s, wall_s, spinup_wall_s, error (None or the message)."""
    ...

def wilson_interval(k: float, n: float, confidence: float = 0.95) -> tuple[float, float]: ...
ENSEMBLE_COLUMNS: tuple[str, ...]
