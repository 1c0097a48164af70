"""The shape of the Python API: caching, read-only arrays, shapes, reprs, stubs."""

from pathlib import Path

import numpy as np
import pytest

import driftwood as dw
from conftest import SCENES, UNIFORM


def test_grid_arrays_are_made_once_and_read_only(short_scene):
    sim = dw.Simulation(short_scene)
    ni, nj = sim.shape
    for name, shape in {"x": (ni + 1, nj + 1), "y": (ni + 1, nj + 1), "xc": (ni, nj), "yc": (ni, nj), "z_b": (ni, nj), "area": (ni, nj)}.items():
        a = getattr(sim, name)
        assert a.shape == shape and a.dtype == np.float64, name
        assert a is getattr(sim, name) is getattr(sim.grid, name), name  # no copy per access
        assert not a.flags.writeable, name
        with pytest.raises(ValueError):
            a[0, 0] = 1.0
    assert sim.grid is sim.grid


def test_flow_fields_are_snapshots_until_the_next_step(short_scene):
    sim = dw.Simulation(short_scene)
    h0 = sim.h
    assert h0 is sim.h and not h0.flags.writeable and h0.shape == sim.shape
    for name in ["h", "hu", "hv", "u", "v", "level", "U", "V"]:
        assert getattr(sim, name).shape == sim.shape, name
    np.testing.assert_array_equal(sim.level, sim.z_b + sim.h)
    sim.step()
    assert sim.h is not h0  # a new snapshot; the old one is unchanged
    assert sim.h is sim.h
    np.testing.assert_array_equal(sim.u, np.where(sim.h > 1e-6, sim.hu / np.where(sim.h > 0, sim.h, 1), 0.0))


def test_reprs_say_what_things_are(short_scene):
    sim = dw.Simulation(short_scene)
    sim.step(2)
    r = repr(sim)
    assert "100 × 10 cells" in r and "2 steps" in r and "logs" in r and "t = " in r
    assert "straight grid 100 × 10 cells" in repr(short_scene)
    assert "100 × 10 cells" in repr(sim.grid)
    assert "steps 2" in str(sim.summary())


def test_scene_sources(tmp_path):
    text = UNIFORM.read_text()
    a = dw.Scene(UNIFORM)
    b = dw.Scene.from_toml(text, name="mine")
    c = dw.Scene(a.to_dict())
    assert a.source == str(UNIFORM) and b.source == "mine" and c.source == "<dict>"
    assert a.text == text and a.end_time == 600.0 and a.output_interval == 60.0
    assert a.title.startswith("Uniform flow")
    for s in (a, b, c):
        sim = dw.Simulation(s)
        sim.step(3)
        assert sim.shape == (100, 10)
    np.testing.assert_array_equal(dw.Simulation(a).h, dw.Simulation(c).h)
    with pytest.raises(dw.ArgumentError):
        dw.Simulation(42)


def test_diagnostics_and_terms(short_scene):
    sim = dw.Simulation(short_scene)
    sim.step(5)
    d = sim.diagnostics_now
    assert set(d) == set(sim.diagnostics_units) >= {"volume", "mass_error", "max_speed", "dt"}
    assert d["volume"] == pytest.approx(sim.volume, rel=1e-15)
    assert sim.diagnostics_units["volume"] == "m3"
    assert any("shallow water" in t for t in sim.active_terms)
    assert "physics terms" in sim.describe()
    assert sim.spinup is None and sim.piers == []
    s, level = sim.centreline_profile()
    assert s.shape == level.shape == (100,)


def test_logs_are_empty_without_driftwood(short_scene):
    sim = dw.Simulation(short_scene)
    assert sim.n_logs == 0
    assert sim.log_pose.shape == (0, 3) and sim.log_velocity.shape == (0, 3)
    assert sim.log_state.shape == (0,) and sim.log_state.dtype == np.uint8
    assert sim.log_elements.shape == (0, 2)


def test_errors_share_one_base():
    for name in ["SceneError", "InputError", "GridError", "NumericalError", "DriftwoodLogError", "OutputError", "ArgumentError", "RunInterrupted"]:
        assert issubclass(getattr(dw, name), dw.DriftwoodError), name
    assert issubclass(dw.DriftwoodError, Exception)


def test_package_ships_stubs_and_py_typed():
    pkg = Path(dw.__file__).parent
    assert (pkg / "py.typed").exists() and (pkg / "_core.pyi").exists()


def test_paper_scenes_parse():
    for path in sorted(SCENES.glob("*.toml")):
        dw.Scene(path)
