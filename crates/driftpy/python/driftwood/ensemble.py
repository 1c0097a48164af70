"""Ensembles: one scene over many seeds and a sweep of scene keys, as a table.

Whether a log is caught at a pier is a matter of chance (Shimizu & Osada 2008: "the
fundamental aspect of the motion of driftwood is probabilistic"), so the answer an engineer
needs is a probability, and how it changes with log length, pier spacing or discharge:

>>> import driftwood as dw
>>> runs = dw.ensemble("scenes/ensemble/pier_pair.toml", seeds=50,
...                    sweep={"driftwood.classes[0].length_m": [2.0, 4.0, 6.0, 8.0]})
>>> p = dw.trapping_probability(runs)          # one row per point, Wilson interval
>>> ax = dw.plot_trapping_probability(p, x="driftwood.classes[0].length_m", path="p.png")

Locally the runs go to the Rust core in one call, in parallel on all cores (rayon; the GIL is
released). Given a ``dask.distributed`` client, they are submitted to its cluster in tasks
of ``runs_per_task`` runs of one point. A run depends only on its scene, overrides and seed
(the flow and the DEM are bitwise independent of threads, and seeds of one point share a
spin-up that is bitwise the one each would make), so the rows are identical whichever way
they ran.
"""

from __future__ import annotations

import itertools
import math
from typing import Any, Iterable, Mapping, Sequence

from . import _core

#: Columns of the run table after the parameter columns, in order (those of the runs CSV of
#: ``driftwood ensemble`` but its overrides column).
RUN_COLUMNS = tuple(_core.ENSEMBLE_COLUMNS)


def _points(
    sweep: Mapping[str, Sequence[Any]] | None,
    points: Iterable[Mapping[str, Any]] | None,
) -> tuple[list[str], list[dict[str, Any]]]:
    """The parameter keys and points: the product of ``sweep`` (first key slowest), each
    combined with each of ``points`` (explicit points, for values that change together)."""
    sweep = dict(sweep or {})
    for key, values in sweep.items():
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise _core.ArgumentError(
                f"sweep[{key!r}] = {values!r}: expected a list of values for the key"
            )
    explicit = [dict(p) for p in points] if points is not None else [{}]
    if not explicit:
        raise _core.ArgumentError("points = []: expected at least one point (a dict)")
    product = [
        dict(zip(sweep.keys(), combo))
        for combo in itertools.product(*(list(v) for v in sweep.values()))
    ]
    keys: list[str] = list(sweep.keys())
    for p in explicit:
        for k in p:
            if k in sweep:
                raise _core.ArgumentError(
                    f"points: key {k!r} is also in sweep; give each key in one of them"
                )
            if k not in keys:
                keys.append(k)
    return keys, [{**s, **p} for s in product for p in explicit]


def _run_chunk(scene, runs, threads=None):
    """One task: a batch of runs of one scene (on a Dask worker, or locally)."""
    return _core.run_ensemble(scene, runs, threads=threads)


def ensemble(
    scene,
    seeds: int = 20,
    *,
    first_seed: int = 1,
    sweep: Mapping[str, Sequence[Any]] | None = None,
    points: Iterable[Mapping[str, Any]] | None = None,
    client=None,
    runs_per_task: int | None = None,
    output: str = "pandas",
    progress: bool = False,
    threads: int | None = None,
):
    """Runs ``scene`` for seeds ``first_seed .. first_seed + seeds - 1`` at every parameter
    point and returns one row per run.

    Parameters
    ----------
    scene : Scene, path or dict
        A scene with a ``[driftwood]`` table.
    sweep : dict of key -> list of values, optional
        Scene keys (dotted, as in ``Scene.with_override``: ``"driftwood.classes[0].length_m"``,
        ``"boundaries.upstream.discharge_m3s"``, ``"piers[1].n_m"``) and their values; every
        combination is a point.
    points : list of dicts, optional
        Explicit points (keys that change together, e.g. both piers' positions for a gap);
        combined with each combination of ``sweep``.
    client : dask.distributed.Client, optional
        Submit the runs to this cluster instead of running them here.
    runs_per_task : int, optional
        Runs per Dask task (all of one point, so they share a spin-up); default: a point's
        seeds split so that there are about four tasks per worker.
    progress : bool
        Locally: a line on stderr as runs finish (at most every 2 s).
    threads : int, optional
        Threads the runs share, locally or per Dask task (default: ``RAYON_NUM_THREADS``, or
        one per core); the rows do not depend on it.
    output : "pandas" or "xarray"
        A ``pandas.DataFrame`` (one row per run: a column per parameter key, then
        ``RUN_COLUMNS``; ``df.attrs["parameters"]`` lists the keys), or an
        ``xarray.Dataset`` indexed by the parameters and the seed.

    Before the first run the scene of every point is validated (``Scene.validate``): a
    mistyped key, a bad value or a scene without ``[driftwood]`` raises (``SceneError``,
    ``ArgumentError``) and nothing runs. A run that fails later (e.g. a numerical blow-up)
    has its message in ``error`` and NaN numbers; the other runs go on.
    """
    if output not in ("pandas", "xarray"):
        raise _core.ArgumentError(f"output = {output!r}: expected 'pandas' or 'xarray'")
    if not (isinstance(seeds, int) and seeds >= 1):
        raise _core.ArgumentError(f"seeds = {seeds!r}: expected an int >= 1")
    if not (isinstance(first_seed, int) and first_seed >= 0):
        raise _core.ArgumentError(f"first_seed = {first_seed!r}: expected an int >= 0")
    scene = scene if isinstance(scene, _core.Scene) else _core.Scene(scene)
    keys, pts = _points(sweep, points)
    seed_list = list(range(first_seed, first_seed + seeds))
    by_point = [[(s, list(p.items())) for s in seed_list] for p in pts]
    # Every point's scene is validated before the first run (the seed changes no check).
    _core.check_ensemble(scene, [runs[0] for runs in by_point])
    if client is None:
        results = _core.run_ensemble(
            scene, [r for runs in by_point for r in runs], progress=progress, threads=threads
        )
    else:
        if runs_per_task is None:
            workers = max(1, len(client.scheduler_info().get("workers", {})))
            tasks_per_point = max(1, math.ceil(4 * workers / len(pts)))
            runs_per_task = max(1, math.ceil(seeds / tasks_per_point))
        if not (isinstance(runs_per_task, int) and runs_per_task >= 1):
            raise _core.ArgumentError(
                f"runs_per_task = {runs_per_task!r}: expected an int >= 1"
            )
        chunks = [
            runs[k : k + runs_per_task]
            for runs in by_point
            for k in range(0, len(runs), runs_per_task)
        ]
        scene_future = client.scatter(scene, broadcast=True)
        futures = client.map(
            _run_chunk, [scene_future] * len(chunks), chunks, threads=threads, pure=False
        )
        results = [row for chunk in client.gather(futures) for row in chunk]
    return _table(keys, pts, seed_list, results, output)


def _table(keys, pts, seed_list, results, output):
    import pandas as pd

    rows = []
    point_of_run = (p for p in pts for _ in seed_list)
    for p, r in zip(point_of_run, results):
        rows.append({**{k: p.get(k) for k in keys}, **{c: r[c] for c in RUN_COLUMNS}})
    df = pd.DataFrame(rows, columns=[*keys, *RUN_COLUMNS])
    df.attrs["parameters"] = list(keys)
    if output == "xarray":
        ds = df.set_index([*keys, "seed"]).to_xarray()
        ds.attrs["parameters"] = list(keys)
        return ds
    return df


def trapping_probability(runs, by: Sequence[str] | None = None, confidence: float = 0.95):
    """The probability that a log is trapped, per parameter point, with its Wilson interval.

    ``runs`` is the table of :func:`ensemble` (a DataFrame; a Dataset is converted); ``by``
    the columns to group by (default: its parameters). Per point: runs, failed, logs
    supplied and trapped over the completed runs, ``trap_probability`` = trapped / supplied,
    ``ci_low``, ``ci_high`` and the mean accumulation rate, backwater rise and wall time.
    With one log per run the interval is exact in its assumptions; with many logs per run,
    logs are not independent (a jam catches the next log) and it is too narrow.
    """
    import pandas as pd

    if not isinstance(runs, pd.DataFrame):
        params = list(runs.attrs.get("parameters", []))
        runs = runs.to_dataframe().reset_index()
        runs.attrs["parameters"] = params
    by = list(runs.attrs.get("parameters", [])) if by is None else list(by)
    for col in by:
        if col not in runs.columns:
            raise _core.ArgumentError(
                f"by: no column {col!r}; the table has {', '.join(map(str, runs.columns))}"
            )
    _core.wilson_interval(0.0, 1.0, confidence)  # checks the confidence
    groups = runs.groupby(by, sort=False, dropna=False) if by else [((), runs)]
    out = []
    for key, g in groups:
        key = key if isinstance(key, tuple) else (key,)
        ok = g[g["error"].isna()]
        supplied = float(ok["logs_supplied"].sum())
        trapped = float(ok["logs_trapped"].sum())
        if supplied > 0:
            p = trapped / supplied
            lo, hi = _core.wilson_interval(trapped, supplied, confidence)
        else:
            p = lo = hi = math.nan
        out.append(
            {
                **dict(zip(by, key)),
                "runs": len(g),
                "failed": len(g) - len(ok),
                "logs_supplied": supplied,
                "logs_trapped": trapped,
                "trap_probability": p,
                "ci_low": lo,
                "ci_high": hi,
                "confidence": confidence,
                "accumulation_rate_mean": ok["accumulation_rate"].mean(),
                "backwater_rise_m_mean": ok["backwater_rise_m"].mean(),
                "wall_s_mean": ok["wall_s"].mean(),
            }
        )
    table = pd.DataFrame(out)
    table.attrs["parameters"] = by
    return table


def plot_trapping_probability(
    summary, x: str, path=None, *, ax=None, group: Sequence[str] | None = None,
    x_label: str | None = None, title: str = "",
):
    """Draws ``trap_probability`` against column ``x`` of a :func:`trapping_probability`
    table with matplotlib, the intervals as error bars, and returns the Axes; one curve per
    value of the ``group`` columns (default: the parameters that take more than one value at
    one x). ``x`` may be any numeric column, e.g. one computed from the parameters
    (``summary["L/B"] = summary[key] / gap``). With ``path``, the figure is also saved there
    (any format matplotlib writes, from the suffix). See ``driftwood.plot``."""
    from .plot import trapping_probability as draw

    ax = draw(summary, x, ax=ax, group=group, x_label=x_label, title=title)
    if path is not None:
        ax.figure.savefig(path, dpi=150)
    return ax
