"""Outputs as labelled arrays (plain xarray with the h5netcdf engine, and
``driftwood.open_output``), the output lifecycle (``with sim.output(path)``,
``close_output``) and the diagnostics history as a DataFrame."""

import h5py
import numpy as np
import pytest

import driftwood as dw

xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")
pd = pytest.importorskip("pandas")

# A short run of the straight channel with logs (scenes/tests/resume_small.toml is the
# smallest scene with driftwood).
from conftest import SCENES  # noqa: E402

LOG_SCENE = SCENES / "tests" / "resume_small.toml"


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    """A finished run with driftwood, written inside ``with sim.output(path)``."""
    path = tmp_path_factory.mktemp("xr") / "run.h5"
    sim = dw.Simulation(dw.Scene(LOG_SCENE))
    with sim.output(path) as entered:
        assert entered is sim
        sim.run()
    return path, sim


def test_the_file_is_complete_and_unlocked_when_the_block_ends(run_file):
    path, sim = run_file
    # default locking: h5py could not open a file the Simulation still held
    with h5py.File(path, "r") as f:
        assert "run_summary" in f.attrs
        assert f["flow/time"].shape[0] == sim.saved_steps >= 2
        assert f["diagnostics/centreline_level"].shape == f["diagnostics/centreline_s"].shape
    # the Simulation is still alive and usable; closing again does nothing
    sim.close_output()
    assert sim.saved_steps >= 2


def test_close_output_releases_the_file(tmp_path, short_scene):
    sim = dw.Simulation(short_scene)
    path = tmp_path / "run.h5"
    sim.open_output(path)
    sim.run(until=30.0)
    with pytest.raises(OSError):
        h5py.File(path, "r")  # locked by the open output
    sim.finish_output()
    sim.close_output()
    with h5py.File(path, "r") as f:
        assert f["flow/time"][()].tolist() == [0.0, 30.0]
    sim.run()  # no output open: runs, saves nothing
    assert sim.saved_steps == 2


def test_a_block_that_raises_closes_the_file_without_finishing_it(tmp_path, short_scene):
    sim = dw.Simulation(short_scene)
    path = tmp_path / "failed.h5"
    with pytest.raises(ZeroDivisionError):
        with sim.output(path):
            sim.run(until=30.0)
            1 / 0
    with h5py.File(path, "r") as f:
        assert f["flow/time"][()].tolist() == [0.0, 30.0]
        assert "run_summary" not in f.attrs


def test_plain_xarray_reads_dims_coordinates_and_units(run_file):
    path, _ = run_file
    with h5py.File(path, "r") as f:
        ni, nj = int(f["grid"].attrs["ni"]), int(f["grid"].attrs["nj"])
        n_logs = int(f["logs"].attrs["n_logs"])
        n_elem = f["logs/elements"].shape[1]
        flow_time = f["flow/time"][()]
        h = f["flow/h"][()]
        xc = f["grid/x_c"][()]

    with xr.open_dataset(path, group="flow", engine="h5netcdf") as flow:
        for name in ("h", "u", "v", "z_s", "U", "V"):
            assert flow[name].dims == ("time", "i", "j"), name
        assert flow.sizes == {"time": len(flow_time), "i": ni, "j": nj}
        assert {"time", "x_c", "y_c"} <= set(flow.coords)
        assert flow.x_c.dims == ("i", "j")
        np.testing.assert_array_equal(flow.x_c.values, xc)
        np.testing.assert_array_equal(flow.time.values, flow_time)
        assert flow.h.attrs["units"] == "m" and flow.u.attrs["units"] == "m s-1"
        assert flow.time.attrs["units"] == "s" and flow.time.dtype == np.float64
        assert flow.h.attrs["long_name"] == "water depth"
        t = float(flow_time[1])
        np.testing.assert_array_equal(flow.h.sel(time=t).values, h[1])

    with xr.open_dataset(path, group="logs", engine="h5netcdf") as logs:
        for name in ("x", "y", "theta", "vx", "vy", "omega", "state"):
            assert logs[name].dims == ("time", "log"), name
        assert logs.sizes["log"] == n_logs
        assert logs.elements.dims == ("time", "element", "xy")
        assert logs.sizes["element"] == n_elem and logs.sizes["xy"] == 2
        assert "class" in logs.coords and logs["class"].dims == ("log",)
        assert logs.theta.attrs["units"] == "rad"
        assert logs.state.attrs["flag_meanings"].split() == list(dw.LOG_STATES)

    with xr.open_dataset(path, group="diagnostics", engine="h5netcdf") as diag:
        assert diag.volume.dims == ("time",) and diag.volume.attrs["units"] == "m3"
        assert diag.centreline_level.dims == ("centreline_s",)
        assert diag.centreline_s.attrs["units"] == "m"

    with xr.open_dataset(path, group="grid", engine="h5netcdf") as grid:
        assert grid.x.dims == ("i_node", "j_node") and grid.sizes["i_node"] == ni + 1
        assert grid.z_b.dims == ("i", "j") and {"x_c", "y_c"} <= set(grid.z_b.coords)
        assert grid.area.attrs["units"] == "m2"


def test_open_output_is_a_datatree_to_select_and_plot(run_file, tmp_path):
    path, sim = run_file
    with dw.open_output(path) as tree:
        assert isinstance(tree, xr.DataTree)
        assert set(tree.children) == {"grid", "flow", "logs", "diagnostics"}
        assert tree.attrs["scene"] == sim.scene.text
        last = tree["flow"].h.sel(time=sim.time)
        assert last.dims == ("i", "j")
        np.testing.assert_array_equal(last.values, sim.h)
        x = tree["logs"].x.sel(time=sim.time).values
        here = np.isfinite(sim.log_pose[:, 0])  # supplied, not passed
        assert here.any()
        np.testing.assert_array_equal(x[here], sim.log_pose[here, 0])
    # closed: a new run may overwrite it (a file still open in a reader is refused)
    copy = tmp_path / "copy.h5"
    copy.write_bytes(path.read_bytes())
    again = dw.Simulation(dw.Scene(LOG_SCENE).with_override("time.end_s", 2.0))
    tree = dw.open_output(copy)
    with pytest.raises(dw.OutputError, match="open in another program"):
        again.open_output(copy)
    tree.close()
    with again.output(copy):
        again.run()
    with dw.open_output(copy) as tree:
        assert tree["flow"].time.values.tolist() == [0.0, 2.0]


def test_diagnostics_history_is_a_dataframe_of_the_saved_rows(run_file):
    path, sim = run_file
    df = sim.diagnostics()
    assert isinstance(df, pd.DataFrame)
    assert df.index.name == "time"
    assert list(df.columns) == list(sim.diagnostics_units)
    assert df.attrs["units"]["volume"] == "m3" and df.attrs["units"]["time"] == "s"
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(df.index.values, f["diagnostics/time"][()])
        for name in df.columns:
            np.testing.assert_array_equal(df[name].values, f["diagnostics"][name][()], err_msg=name)
    assert df["volume"].iloc[-1] == sim.diagnostics_now["volume"]


def test_diagnostics_history_is_empty_without_output(short_scene):
    sim = dw.Simulation(short_scene)
    sim.step(3)
    df = sim.diagnostics()
    assert len(df) == 0 and "volume" in df.columns
