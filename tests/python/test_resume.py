"""Simulation.resume: a run stopped part-way (the object dropped without finish_output, as a
killed script leaves it) continues from its checkpoint to bitwise the file of a run never
stopped; bad use raises the error that names the file or the key, and the file is kept."""

from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest

import driftwood as dw
from conftest import SCENES

RESUME = SCENES / "tests" / "resume_small.toml"


def datasets(path):
    """Every dataset but /checkpoint, as raw bytes (strings as their text)."""
    out = {}
    with h5py.File(path, "r") as f:

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and not name.startswith("checkpoint"):
                v = obj[()]
                out[name] = repr(v.tolist()) if v.dtype.kind == "O" else (v.shape, v.tobytes())

        f.visititems(visit)
        out["@scene"] = f.attrs["scene"]
    return out


def full_run(path, scene):
    sim = dw.Simulation(scene)
    sim.open_output(path)
    sim.run()
    sim.finish_output()
    del sim


def test_a_stopped_run_resumes_to_the_same_file(tmp_path):
    full = tmp_path / "full.h5"
    full_run(full, dw.Scene(RESUME))

    part = tmp_path / "part.h5"
    sim = dw.Simulation(dw.Scene(RESUME))
    sim.open_output(part)
    # flow steps as the full run takes them (run(until=t) would shorten the last one to end
    # at t), stopped between two saved steps: the checkpoint is after the last flow step
    sim.step(150)
    stopped_at = sim.time
    del sim
    assert 0.0 < stopped_at < 12.0 and stopped_at % 2.0 != 0.0

    sim = dw.Simulation.resume(dw.Scene(RESUME), part)
    assert sim.time == stopped_at
    assert sim.saved_steps == int(stopped_at // 2.0) + 1  # t = 0, 2, 4, ... s
    sim.run()
    # the diagnostics history holds the rows kept from the file and those of the resumed run
    history = sim.diagnostics()
    with h5py.File(full, "r") as f:
        np.testing.assert_array_equal(history.index.values, f["diagnostics/time"][()])
        np.testing.assert_array_equal(history["volume"].values, f["diagnostics/volume"][()])
    sim.finish_output()
    del sim
    a, b = datasets(full), datasets(part)
    assert len(a) > 40
    differ = [k for k in a.keys() | b.keys() if a.get(k) != b.get(k)]
    assert not differ, differ
    assert (tmp_path / "full.csv").read_text() == (tmp_path / "part.csv").read_text()


def test_bad_resume_names_the_file_or_the_key_and_keeps_the_file(tmp_path):
    missing = tmp_path / "missing.h5"
    with pytest.raises(dw.OutputError, match="missing.h5.*does not exist"):
        dw.Simulation.resume(dw.Scene(RESUME), missing)
    assert not missing.exists()

    done = tmp_path / "done.h5"
    short = dw.Scene(RESUME).with_overrides({"time.end_s": 2.0})
    full_run(done, short)
    before = done.read_bytes()
    other = short.with_overrides({"grid.cells_along": 41})
    with pytest.raises(dw.SceneError, match=r"grid\.cells_along.*41") as e:
        dw.Simulation.resume(other, done)
    assert e.value.key == "grid.cells_along"
    not_driftwood = tmp_path / "plain.h5"
    with h5py.File(not_driftwood, "w") as f:
        f["x"] = np.arange(3.0)
    with pytest.raises(dw.OutputError, match="not a driftwood output"):
        dw.Simulation.resume(short, not_driftwood)
    assert done.read_bytes() == before

    # a copy still resumes, and runs on past its old end
    copy = tmp_path / "copy.h5"
    shutil.copy(done, copy)
    sim = dw.Simulation.resume(dw.Scene(RESUME).with_overrides({"time.end_s": 4.0}), copy)
    assert sim.time == 2.0 and sim.end_time == 4.0
    sim.run()
    sim.finish_output()
    del sim
    with h5py.File(copy, "r") as f:
        assert list(f["flow/time"][()]) == [0.0, 2.0, 4.0]


def test_a_python_override_error_names_the_python_override():
    with pytest.raises(dw.SceneError) as e:
        dw.Simulation(dw.Scene(RESUME).with_overrides({"grid.cells_along": 0}))
    message = str(e.value)
    assert 'Scene.with_override("grid.cells_along", 0)' in message, message
    assert "--set" not in message, message
