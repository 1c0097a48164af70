"""Grids from the user's numpy arrays: a channel built by hand, run in a closed basin."""

import numpy as np
import pytest

import driftwood as dw

NI, NJ = 60, 8
LENGTH, WIDTH = 300.0, 20.0


def hand_built_channel(bend=0.0):
    """Nodes (NI+1, NJ+1) of a straight (or gently bent) channel, i downstream, j from the
    left bank (y = +W/2) to the right bank; bed with a bump in the middle."""
    s = np.linspace(0.0, LENGTH, NI + 1)[:, None]
    n = np.linspace(WIDTH / 2, -WIDTH / 2, NJ + 1)[None, :]
    x = s + 0.0 * n
    y = n + bend * np.sin(np.pi * s / LENGTH) * WIDTH
    z = 0.3 * np.exp(-(((s - LENGTH / 2) / 30.0) ** 2)) + 0.0 * n
    return x, y, z


def basin(grid, initial):
    return dw.Scene.from_dict(
        {
            "grid": grid,
            "initial": initial,
            "boundaries": {"upstream": {"kind": "wall"}, "downstream": {"kind": "wall"}},
            "time": {"end_s": 60.0},
        }
    )


def test_grid_from_arrays_keeps_the_nodes_exactly():
    x, y, z = hand_built_channel(bend=0.3)
    g = dw.Grid.from_arrays(x, y, z)
    assert (g.ni, g.nj) == (NI, NJ) and g.shape == (NI, NJ)
    np.testing.assert_array_equal(g.x, x)
    np.testing.assert_array_equal(g.y, y)
    np.testing.assert_array_equal(g.z_nodes, z)
    assert g.xc.shape == g.z_b.shape == g.area.shape == (NI, NJ)
    # Cell bed = mean of the four nodes; cells fill the channel.
    np.testing.assert_allclose(g.z_b, 0.25 * (z[:-1, :-1] + z[1:, :-1] + z[:-1, 1:] + z[1:, 1:]), rtol=0, atol=1e-15)
    assert g.area.sum() == pytest.approx(LENGTH * WIDTH, rel=1e-12)
    assert g.locate(150.0, 0.5) is not None and g.locate(-10.0, 0.0) is None
    assert "60 × 8 cells" in repr(g)


def test_closed_basin_on_a_user_grid_conserves_volume():
    x, y, z = hand_built_channel(bend=0.3)
    grid = dw.Grid.from_arrays(x, y, z)
    sim = dw.Simulation(basin(grid, {"kind": "dam_break", "dam_s_m": 100.0, "level_left_m": 1.0, "level_right_m": 0.5}))
    # The simulation's grid is the user's, node for node.
    np.testing.assert_array_equal(sim.x, x)
    np.testing.assert_array_equal(sim.z_b, grid.z_b)
    v0 = sim.volume
    sim.step(200)
    assert sim.steps == 200 and sim.time > 0
    assert abs(sim.volume - v0) / v0 < 1e-12
    assert abs(sim.mass_error) < 1e-12
    assert sim.diagnostics_now["inflow_volume"] == sim.diagnostics_now["outflow_volume"] == 0.0
    # The dam-break wave moved water downstream of the dam.
    assert sim.h[NI // 2 :].sum() > (0.5 - grid.z_b[NI // 2 :]).clip(0).sum()


def test_lake_at_rest_over_the_bump_stays_at_rest():
    x, y, z = hand_built_channel(bend=0.3)
    sim = dw.Simulation(basin(dw.Grid.from_arrays(x, y, z), {"kind": "level", "level_m": 0.8}))
    sim.step(100)
    assert np.abs(sim.u).max() < 1e-10 and np.abs(sim.v).max() < 1e-10
    np.testing.assert_allclose(sim.level, 0.8, rtol=0, atol=1e-12)


def test_grid_file_round_trip_and_with_grid(tmp_path):
    x, y, z = hand_built_channel()
    g = dw.Grid.from_arrays(x, y, z)
    g.to_file(tmp_path / "nodes.txt")
    g2 = dw.Grid.from_file(tmp_path / "nodes.txt")
    np.testing.assert_array_equal(g2.x, g.x)
    np.testing.assert_array_equal(g2.z_b, g.z_b)
    scene = basin(g, {"kind": "depth", "depth_m": 0.5})
    other = scene.with_grid(g2)
    assert 'kind = "file"' in other.text
    assert dw.Simulation(other).shape == (NI, NJ)


def test_bad_user_grids():
    x, y, z = hand_built_channel()
    with pytest.raises(dw.ArgumentError) as info:
        dw.Grid.from_arrays(x, y[:-1], z)
    assert info.value.name == "y"
    folded = x.copy()
    folded[10, 3], folded[11, 3] = folded[11, 3], folded[10, 3]  # swap two nodes: cells invert
    with pytest.raises(dw.GridError) as info:
        dw.Grid.from_arrays(folded, y, z)
    i, j = info.value.cell
    assert 9 <= i <= 11 and 2 <= j <= 3
    generated = dw.Grid.generate("straight", length_m=100.0, cells_along=10, cells_across=4)
    assert generated.z_nodes is None
    with pytest.raises(dw.ArgumentError, match="node elevations"):
        dw.Scene.from_dict({"grid": generated})


def test_generated_grid_matches_the_scene_grid():
    from conftest import UNIFORM

    scene = dw.Scene(UNIFORM)
    g = dw.Grid.generate("straight", length_m=1000.0, cells_along=100, cells_across=10, bed={"slope": 0.01})
    sim = dw.Simulation(scene)
    np.testing.assert_array_equal(g.x, sim.x)
    np.testing.assert_array_equal(g.z_b, sim.z_b)
    np.testing.assert_array_equal(dw.Grid.from_scene(scene).area, sim.area)
    with pytest.raises(dw.SceneError) as info:
        dw.Grid.generate("meander", width_m=-1.0)
    assert info.value.key == "grid.width_m"


@pytest.mark.parametrize(
    "bad, expected_value",
    [
        (lambda x: x[:, 0], "shape (61,)"),  # 1-D
        (lambda x: x[:, :, None], "shape (61, 9, 1)"),  # 3-D
        (lambda x: 3.0, "shape ()"),  # a scalar
        (lambda x: x[:1], "shape (1, 9)"),  # one node row: no cell
    ],
)
def test_node_arrays_of_the_wrong_dimension_name_array_and_shape(bad, expected_value):
    x, y, z = hand_built_channel()
    with pytest.raises(dw.ArgumentError) as info:
        dw.Grid.from_arrays(bad(x), y, z)
    e = info.value
    assert (e.name, e.value) == ("x", expected_value), e
    assert "(ni+1, nj+1)" in e.allowed
    with pytest.raises(dw.ArgumentError) as info:
        dw.Grid.from_arrays(x, y, z[:, :4])
    assert (info.value.name, info.value.value) == ("z_b", "shape (61, 4)")
    assert info.value.allowed == "shape (61, 9), that of x"
    with pytest.raises(dw.ArgumentError) as info:
        dw.Grid.from_arrays(x, [["a"] * 9] * 61, z)
    assert info.value.name == "y" and "numbers" in info.value.allowed


def test_nan_names_the_array_and_the_node():
    x, y, z = hand_built_channel()
    z = z.copy()
    z[12, 5] = np.nan
    with pytest.raises(dw.ArgumentError) as info:
        dw.Grid.from_arrays(x, y, z)
    assert (info.value.name, info.value.value) == ("z_b", "NaN at node (i=12, j=5)")


def test_transposed_and_flipped_arrays_say_so_instead_of_a_fold():
    s = np.linspace(0.0, LENGTH, NI + 1)
    n = np.linspace(WIDTH / 2, -WIDTH / 2, NJ + 1)
    # numpy.meshgrid's default indexing="xy": arrays (NJ+1, NI+1)
    x, y = np.meshgrid(s, n)
    with pytest.raises(dw.GridError, match="transposed") as info:
        dw.Grid.from_arrays(x, y, np.zeros_like(x))
    assert 'indexing="ij"' in str(info.value) and "folds" not in str(info.value)
    x, y = np.meshgrid(s, n, indexing="ij")
    grid = dw.Grid.from_arrays(x, y, np.zeros_like(x))
    assert grid.shape == (NI, NJ)
    # j from the right bank
    with pytest.raises(dw.GridError, match="j runs from the right bank") as info:
        dw.Grid.from_arrays(x[:, ::-1], y[:, ::-1], np.zeros_like(x))
    assert "x[:, ::-1]" in str(info.value)


def test_grid_from_banks_and_from_centreline_arrays_agree_with_the_scene_from_files(tmp_path):
    # A gently curved channel 20 m wide: its banks as arrays, and the same lines as CSV files
    # of a banks scene; the fitted grids are the same node for node.
    s = np.linspace(0.0, 200.0, 41)
    c = np.column_stack([s, 15.0 * np.sin(np.pi * s / 200.0)])
    t = np.gradient(c, axis=0)
    normal = np.column_stack([-t[:, 1], t[:, 0]]) / np.hypot(t[:, 0], t[:, 1])[:, None]
    left, right = c + 10.0 * normal, c - 10.0 * normal
    g = dw.Grid.from_banks(left, right, cells_along=40, cells_across=8, bed={"slope": 0.001})
    assert (g.ni, g.nj) == (40, 8)
    for name, line in (("left.csv", left), ("right.csv", right)):
        np.savetxt(tmp_path / name, line, delimiter=",")
    scene = dw.Scene.from_dict(
        {
            "grid": {"kind": "banks", "left_bank": "left.csv", "right_bank": "right.csv",
                     "cells_along": 40, "cells_across": 8},
            "bed": {"slope": 0.001},
            "initial": {"kind": "depth", "depth_m": 1.0},
            "boundaries": {"upstream": {"kind": "wall"}, "downstream": {"kind": "wall"}},
            "time": {"end_s": 1.0},
        },
        base_dir=tmp_path,
    )
    f = dw.Grid.from_scene(scene)
    np.testing.assert_allclose(g.x, f.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(g.y, f.y, rtol=0, atol=1e-9)
    np.testing.assert_allclose(g.z_b, f.z_b, rtol=0, atol=1e-12)
    # the centreline with its width: a channel of the same width along the same line
    k = dw.Grid.from_centreline(c, width_m=20.0, cells_along=40, cells_across=8)
    assert (k.ni, k.nj) == (40, 8)
    widths = np.hypot(k.x[:, 0] - k.x[:, -1], k.y[:, 0] - k.y[:, -1])
    np.testing.assert_allclose(widths, 20.0, rtol=2e-2)
    k3 = dw.Grid.from_centreline(np.column_stack([c, np.full(len(c), 20.0)]), cells_along=40, cells_across=8)
    np.testing.assert_allclose(k3.x, k.x, rtol=0, atol=1e-9)


def test_grid_from_banks_errors_name_the_array():
    s = np.linspace(0.0, 100.0, 11)
    left = np.column_stack([s, np.full_like(s, 5.0)])
    right = np.column_stack([s, np.full_like(s, -5.0)])
    with pytest.raises(dw.ArgumentError, match="left.*shape \\(11,\\)"):
        dw.Grid.from_banks(s, right, cells_along=10, cells_across=4)
    bad = left.copy()
    bad[3, 1] = np.nan
    with pytest.raises(dw.ArgumentError, match="left\\[3\\]"):
        dw.Grid.from_banks(bad, right, cells_along=10, cells_across=4)
    # banks that cross: the scene's error, naming the argument rather than a temporary file
    crossing = right.copy()
    crossing[5, 1] = 8.0
    with pytest.raises(dw.SceneError) as e:
        dw.Grid.from_banks(left, crossing, cells_along=10, cells_across=4)
    assert "`right` (the array)" in str(e.value) or "`left` (the array)" in str(e.value), str(e.value)
    assert "driftwood-lines-" not in str(e.value)
