"""matplotlib figures of a run: each function draws on ``ax`` (a new figure's Axes when
None) and returns the Axes, to be styled, combined and saved as any matplotlib plot.

- :func:`plan_view` — a field over the grid with the piers, the tree zones and the logs by
  state (the paper's Figs. 3, 4, 6), from a ``Simulation`` now;
- :func:`accumulation` — the accumulation rate (trapped / supplied) over time (Fig. 7);
- :func:`centreline_profile` — the water level along the centreline, with and without the
  logs (Fig. 8);
- :func:`trapping_probability` — the probability that a log is trapped against a swept
  parameter, with its interval (``driftwood.plot_trapping_probability``).

The numbers all come from the core (fields, piers, trees, logs, diagnostics, the centreline
profile); this module only draws them. matplotlib is an optional dependency
(``pip install ./crates/driftpy[plot]``).
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from . import _core

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: Colours of the log states (``LOG_STATES``); logs not supplied yet are not drawn.
STATE_COLOURS = {
    "floating": "saddlebrown",
    "grounded": "darkorange",
    "trapped": "crimson",
    "passed": "grey",
}

#: The named fields of :func:`plan_view`: (label, colour map).
FIELDS = {
    "depth": ("depth h [m]", "Blues"),
    "speed": ("speed |u| [m/s]", "viridis"),
    "level": ("water level z_s [m]", "cividis"),
    "bed": ("bed elevation z_b [m]", "terrain"),
}


def _axes(ax: "Axes | None") -> "Axes":
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.figure(layout="constrained").add_subplot()


def _field(sim: "_core.Simulation", field: str | np.ndarray) -> tuple[np.ndarray, str, str]:
    if isinstance(field, str):
        if field not in FIELDS:
            raise _core.ArgumentError(
                f"field = {field!r}: expected one of {', '.join(FIELDS)} or an (ni, nj) array"
            )
        label, cmap = FIELDS[field]
        values = {
            "depth": lambda: sim.h,
            "speed": lambda: np.hypot(sim.u, sim.v),
            "level": lambda: np.where(sim.h > 0, sim.level, np.nan),
            "bed": lambda: sim.z_b,
        }[field]()
        return values, label, cmap
    values = np.asarray(field, dtype=float)
    if values.shape != sim.shape:
        raise _core.ArgumentError(
            f"field: shape {values.shape}: expected the cell shape (ni, nj) = {sim.shape}"
        )
    return values, "", "viridis"


def _pier_outline(p: dict[str, Any]) -> np.ndarray:
    """The pier's plan outline in world coordinates: a rectangle, or for ``round_nosed`` a
    rectangle with semicircular nose and tail of diameter ``width`` within ``length``."""
    half_l, half_w = 0.5 * p["length"], 0.5 * p["width"]
    if p.get("shape") == "round_nosed" and half_l > half_w:
        a = np.linspace(-np.pi / 2, np.pi / 2, 13)
        nose = np.c_[half_l - half_w + half_w * np.cos(a), half_w * np.sin(a)]
        local = np.r_[nose, -nose]
    else:
        local = np.array([[-half_l, -half_w], [half_l, -half_w], [half_l, half_w], [-half_l, half_w]])
    c, s = np.cos(p["angle"]), np.sin(p["angle"])
    return np.c_[p["x"] + c * local[:, 0] - s * local[:, 1], p["y"] + s * local[:, 0] + c * local[:, 1]]


def _zone_outline(grid: "_core.Grid", t: dict[str, float], points: int = 40) -> np.ndarray:
    """A tree zone's outline: its (s, n) rectangle mapped to the world along the channel."""
    s = np.linspace(t["s_from"], t["s_to"], points)
    n0, n1 = t["n_from"], t["n_to"]
    edge = [(si, n0) for si in s] + [(si, n1) for si in s[::-1]]
    return np.array([grid.channel_to_world(si, ni) for si, ni in edge])


def plan_view(
    sim: "_core.Simulation",
    field: str | np.ndarray = "depth",
    *,
    ax: "Axes | None" = None,
    piers: bool = True,
    trees: bool = True,
    logs: bool = True,
    cmap: str | None = None,
    colorbar: bool = True,
    marker_size: float = 2.0,
) -> "Axes":
    """The plan view of ``sim`` now: ``field`` over the grid (``"depth"``, ``"speed"``,
    ``"level"``, ``"bed"``, or an (ni, nj) array), the piers (filled, black), the riparian tree
    zones (green outlines) and the logs' elements coloured by state (floating, grounded,
    trapped, passed; :data:`STATE_COLOURS`), with a legend of what is drawn. Axes in metres,
    equal aspect, limited to the grid. Returns the Axes."""
    from matplotlib.patches import Polygon

    ax = _axes(ax)
    values, label, default_cmap = _field(sim, field)
    mesh = ax.pcolormesh(sim.x, sim.y, values, cmap=cmap or default_cmap, shading="flat")
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=label)
    if piers:
        for k, p in enumerate(sim.piers):
            ax.add_patch(
                Polygon(_pier_outline(p), closed=True, facecolor="black", edgecolor="black",
                        label="piers" if k == 0 else None, zorder=3)
            )
    if trees:
        for k, t in enumerate(sim.trees):
            ax.add_patch(
                Polygon(_zone_outline(sim.grid, t), closed=True, fill=False, edgecolor="forestgreen",
                        hatch="..", label="trees" if k == 0 else None, zorder=2)
            )
    if logs and sim.n_logs:
        first = sim.log_first_element.astype(np.int64)
        state_of_element = np.repeat(sim.log_state, np.diff(first))
        xy = sim.log_elements
        for value, name in enumerate(_core.LOG_STATES):
            colour = STATE_COLOURS.get(name)
            mine = state_of_element == value
            if colour is None or not mine.any():
                continue
            ax.scatter(xy[mine, 0], xy[mine, 1], s=marker_size, color=colour, label=f"logs {name}",
                       zorder=4, linewidths=0)
    ax.set_xlim(float(np.min(sim.x)), float(np.max(sim.x)))
    ax.set_ylim(float(np.min(sim.y)), float(np.max(sim.y)))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"t = {sim.time:.1f} s")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize="small", markerscale=3)
    return ax


def _diagnostics(source: Any):
    """The diagnostics of a Simulation, an output path, a DataTree or a DataFrame, as a
    DataFrame indexed by time."""
    import pandas as pd

    if isinstance(source, _core.Simulation):
        return source.diagnostics()
    if isinstance(source, pd.DataFrame):
        return source
    if isinstance(source, (str, os.PathLike)):
        from .output import open_output

        with open_output(source) as tree:
            return tree["diagnostics"].to_dataset().drop_dims("centreline_s", errors="ignore").to_dataframe()
    if hasattr(source, "children") and "diagnostics" in source.children:
        return source["diagnostics"].to_dataset().drop_dims("centreline_s", errors="ignore").to_dataframe()
    raise _core.ArgumentError(
        f"source = {type(source).__name__}: expected a Simulation, an output path, a DataTree "
        "(open_output) or a diagnostics DataFrame"
    )


def accumulation(
    source: Any,
    *,
    ax: "Axes | None" = None,
    label: str | None = None,
    **style: Any,
) -> "Axes":
    """The accumulation rate (trapped / supplied logs, the paper's Fig. 7) over time, from a
    ``Simulation`` (its saved diagnostics), an output file, an ``open_output`` tree or a
    diagnostics DataFrame; ``style`` goes to ``ax.plot``. Call it again with the same ``ax``
    to compare runs. Returns the Axes."""
    df = _diagnostics(source)
    if "accumulation_rate" not in df.columns:
        raise _core.ArgumentError(
            "source: no accumulation_rate in its diagnostics (a scene without [driftwood], "
            "or no output saved yet)"
        )
    ax = _axes(ax)
    ax.plot(df.index.to_numpy(), df["accumulation_rate"].to_numpy(), label=label, **style)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("accumulation rate (trapped / supplied) [-]")
    ax.set_ylim(0.0, 1.0)
    if label is not None:
        ax.legend()
    return ax


def centreline_profile(
    source: Any,
    *,
    ax: "Axes | None" = None,
    reference: bool = True,
    label: str | None = None,
) -> "Axes":
    """The water level along the centreline (the paper's Fig. 8): solid, and dashed for the
    reference run without the logs when the run has one and ``reference`` is True. From a
    ``Simulation`` (now) or the end of a run's output (a path or an ``open_output`` tree).
    Returns the Axes."""
    if isinstance(source, _core.Simulation):
        s, level = source.centreline_profile()
        try:
            ref = source.centreline_profile(reference=True)[1] if reference else None
        except _core.ArgumentError:
            ref = None
    else:
        if isinstance(source, (str, os.PathLike)):
            from .output import open_output

            with open_output(source) as tree:
                return centreline_profile(tree, ax=ax, reference=reference, label=label)
        d = source["diagnostics"]
        if "centreline_level" not in d:
            raise _core.ArgumentError(
                "source: no centreline_level in /diagnostics (written by finish_output)"
            )
        s = d["centreline_s"].to_numpy()
        level = d["centreline_level"].to_numpy()
        has_ref = reference and "centreline_level_reference" in d
        ref = d["centreline_level_reference"].to_numpy() if has_ref else None
    ax = _axes(ax)
    (line,) = ax.plot(s, level, label=label or "with driftwood")
    if ref is not None:
        ax.plot(s, ref, linestyle="--", color=line.get_color(), label="without driftwood")
    ax.set_xlabel("distance along the centreline s [m]")
    ax.set_ylabel("water level [m]")
    ax.legend()
    return ax


def trapping_probability(
    summary,
    x: str,
    *,
    ax: "Axes | None" = None,
    group: Sequence[str] | None = None,
    x_label: str | None = None,
    title: str = "",
) -> "Axes":
    """``trap_probability`` against column ``x`` of a ``driftwood.trapping_probability``
    table, with its interval as error bars; one curve per value of the ``group`` columns
    (default: the parameters that take more than one value at one x). Returns the Axes."""
    if x not in summary.columns:
        raise _core.ArgumentError(
            f"x: no column {x!r}; the table has {', '.join(map(str, summary.columns))}"
        )
    params = list(summary.attrs.get("parameters", []))
    if group is None:
        # The parameters that vary at one x (not those x is made from, like L for L/B).
        group = [
            c
            for c in params
            if c != x and summary.groupby(x, dropna=False)[c].nunique(dropna=False).max() > 1
        ]
    group = list(group)
    data = summary[summary["trap_probability"].notna()].sort_values(x)
    parts = data.groupby(group, sort=False) if group else [((), data)]
    ax = _axes(ax)
    for key, g in parts:
        key = key if isinstance(key, tuple) else (key,)
        name = ", ".join(f"{k} = {v}" for k, v in zip(group, key)) or (
            f"{100 * float(g['confidence'].iloc[0]):.0f} % Wilson interval"
        )
        p = g["trap_probability"].to_numpy(dtype=float)
        err = np.vstack([p - g["ci_low"].to_numpy(dtype=float), g["ci_high"].to_numpy(dtype=float) - p])
        ax.errorbar(g[x].to_numpy(dtype=float), p, yerr=err, marker="o", capsize=3, label=name)
    ax.set_xlabel(x_label or x)
    ax.set_ylabel("trapping probability [-]")
    ax.set_ylim(0.0, 1.0)
    if title:
        ax.set_title(title)
    ax.legend()
    return ax
