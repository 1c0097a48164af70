"""A run's HDF5 output as labelled arrays: ``open_output(path)`` gives an ``xarray.DataTree``.

The file the core writes carries HDF5 dimension scales and CF attributes (``units``,
``long_name``, ``coordinates``), so xarray's ``h5netcdf`` engine reads it as it stands; this
module only picks the groups a user looks at. The layout is documented in the core
(``driftcore::output``) and in the README's Output section.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import xarray

# The groups of an output a reader wants, in the order they are shown; `/checkpoint` (the
# run's state for `Simulation.resume`) is left out.
GROUPS = ("grid", "flow", "logs", "diagnostics")


def open_output(path: str | os.PathLike[str]) -> "xarray.DataTree":
    """Opens the output of a run (``driftwood run``, ``Simulation.open_output``,
    ``Simulation.output`` or ``Simulation.write``) lazily as an ``xarray.DataTree``:

    - ``/`` — the attributes ``scene`` (the scene TOML), ``scene_dir`` (its folder), ``program_version``, ``created_by``,
      ``layout_version``, ``run_summary``;
    - ``grid`` — ``x``, ``y`` over (i_node, j_node); ``z_b``, ``area`` over (i, j) with the
      coordinates ``x_c``, ``y_c``;
    - ``flow`` — ``h``, ``u``, ``v``, ``z_s``, ``U``, ``V`` over (time, i, j) with the
      coordinates ``time`` [s], ``x_c``, ``y_c``: ``tree["flow"].h.sel(time=60.0)``;
    - ``logs`` (with driftwood) — ``x``, ``y``, ``theta``, ``vx``, ``vy``, ``omega``, ``state``
      over (time, log) with the coordinate ``class``; ``elements`` over (time, element, xy);
    - ``diagnostics`` — one series per diagnostic over ``time``, and at the end of a run
      ``centreline_level`` (and ``centreline_level_reference``) over ``centreline_s`` [m].

    Every variable has ``units`` (UDUNITS) and most a ``long_name``. The file stays open
    (read-only, locked) until ``tree.close()``, or use ``with open_output(path) as tree:``.
    A run that is still writing the file holds it: close its output first.
    """
    import xarray as xr

    # every axis of the groups kept has a dimension scale; "sort" names those of /checkpoint
    groups = xr.open_groups(path, engine="h5netcdf", phony_dims="sort")
    keep = {"/": groups["/"]}
    keep.update({f"/{g}": groups[f"/{g}"] for g in GROUPS if f"/{g}" in groups})
    tree = xr.DataTree.from_dict(keep)

    def close() -> None:
        for ds in groups.values():
            ds.close()

    tree.set_close(close)
    return tree
