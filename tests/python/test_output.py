"""The arrays a Simulation exposes are what its HDF5 output holds."""

import h5py
import numpy as np

import driftwood as dw


def test_write_snapshot_matches_arrays(tmp_path, short_scene):
    sim = dw.Simulation(short_scene)
    sim.step(25)
    path = tmp_path / "snap.h5"
    sim.write(path)
    assert path.exists() and path.with_suffix(".xmf").exists()
    with h5py.File(path, "r") as f:  # closed by `write`: no locking needed
        assert f.attrs["scene"] == sim.scene.text
        assert f["grid"].attrs["ni"] == sim.grid.ni and f["grid"].attrs["nj"] == sim.grid.nj
        for name, attr in {"x": "x", "y": "y", "z_b": "z_b", "area": "area", "x_c": "xc", "y_c": "yc"}.items():
            np.testing.assert_array_equal(f["grid"][name][()], getattr(sim, attr), err_msg=name)
        assert f["flow/time"][()].tolist() == [sim.time]
        for name, attr in {"h": "h", "u": "u", "v": "v", "z_s": "level", "U": "U", "V": "V"}.items():
            np.testing.assert_array_equal(f["flow"][name][0], getattr(sim, attr), err_msg=name)
        assert f["flow/h"].attrs["units"] in ("m", b"m")
        diag = sim.diagnostics_now
        for name, value in diag.items():
            assert f["diagnostics"][name][0] == value, name
        assert diag["dt"] == sim.dt > 0


def test_open_output_saves_on_schedule(tmp_path, short_scene):
    sim = dw.Simulation(short_scene)
    path = tmp_path / "run.h5"
    sim.open_output(path)
    sim.run(until=45.0)
    with h5py.File(path, "r", locking=False) as f:
        assert f["flow/time"][()].tolist() == [0.0, 30.0]
        np.testing.assert_array_equal(f["grid/x"][()], sim.x)
    sim.run()
    sim.finish_output()
    with h5py.File(path, "r", locking=False) as f:
        assert f["flow/time"][()].tolist() == [0.0, 30.0, 60.0, 90.0, 120.0]
        np.testing.assert_array_equal(f["flow/h"][-1], sim.h)
        assert "run_summary" in f.attrs
        s, level = sim.centreline_profile()
        np.testing.assert_array_equal(f["diagnostics/centreline_level"][()], level)
    assert sim.saved_steps == 5


def test_output_error_names_the_path(tmp_path, short_scene):
    sim = dw.Simulation(short_scene)
    bad = tmp_path / "no" / "such" / "dir" / "out.h5"
    try:
        sim.write(bad)
    except dw.OutputError as e:
        assert str(bad) in e.path and isinstance(e, dw.DriftwoodError)
    else:
        raise AssertionError("writing into a missing directory did not fail")
