"""iRIC project files (CGNS on HDF5) written with h5py in iRIC's layout and read back through a
scene with `[grid] kind = "cgns"`: nodes as written, cell beds from the node elevations, j reversed when the
file's j runs from the right bank, and a file without a grid refused with its name."""

import h5py
import numpy as np
import pytest

import driftwood as dw

NI, NJ = 24, 6  # cells
LENGTH, WIDTH = 120.0, 12.0


def node(parent, name, label, data=None):
    """A CGNS node as iRIC writes it: a group with fixed 33-byte name/label/type attributes
    and its values in a dataset named " data"."""
    g = parent.create_group(name)
    for attr, text in (("name", name), ("label", label), ("type", "MT" if data is None else "R8")):
        g.attrs.create(attr, np.bytes_(text), dtype="S33")
    if data is not None:
        g.create_dataset(" data", data=np.asarray(data, dtype=np.float64))
    return g


def write_iric(path, x, y, z, solver="Nays2DH"):
    """x, y, z of (NI+1, NJ+1) nodes, i downstream, j as given, in iRIC's layout: the base
    iRIC, zone iRICZone, coordinates stored (jsize, isize) with i fastest."""
    isize, jsize = x.shape
    with h5py.File(path, "w") as f:
        base = node(f, "iRIC", "CGNSBase_t", [2.0, 2.0])
        info = node(base, "SolverInformation", "UserDefinedData_t")
        name = node(info, "Name", "DataArray_t")
        name.create_dataset(" data", data=np.frombuffer(solver.encode() + b"\0", dtype=np.int8))
        zone = node(base, "iRICZone", "Zone_t", [[isize, jsize], [isize - 1, jsize - 1], [0, 0]])
        coords = node(zone, "GridCoordinates", "GridCoordinates_t")
        node(coords, "CoordinateX", "DataArray_t", x.T)
        node(coords, "CoordinateY", "DataArray_t", y.T)
        gc = node(zone, "GridConditions", "UserDefinedData_t")
        elevation = node(gc, "Elevation", "UserDefinedData_t")
        node(elevation, "Value", "DataArray_t", z.T)


def bent_reach():
    """A gently bent reach; j from the RIGHT bank to the left (iRIC's usual order)."""
    s = np.linspace(0.0, LENGTH, NI + 1)[:, None]
    n = np.linspace(-WIDTH / 2, WIDTH / 2, NJ + 1)[None, :]
    x = s + 0.0 * n
    y = n + 4.0 * np.sin(np.pi * s / LENGTH)
    z = 10.0 - 0.002 * s + 0.05 * (n / WIDTH) ** 2
    return x, y, z


def scene(path):
    return dw.Scene.from_dict(
        {
            "grid": {"kind": "cgns", "path": str(path)},
            "flow": {"manning_n": 0.03},
            "initial": {"kind": "depth", "depth_m": 1.0},
            "boundaries": {"upstream": {"kind": "wall"}, "downstream": {"kind": "wall"}},
            "time": {"end_s": 1.0},
        }
    )


def test_an_h5py_written_iric_file_is_read_back_node_for_node(tmp_path):
    x, y, z = bent_reach()
    path = tmp_path / "Case1.cgn"
    write_iric(path, x, y, z)
    g = dw.Grid.from_scene(scene(path))
    assert (g.ni, g.nj) == (NI, NJ)
    # The file's j runs from the right bank: driftwood's from the left, so the columns reverse.
    np.testing.assert_array_equal(g.x, x[:, ::-1])
    np.testing.assert_array_equal(g.y, y[:, ::-1])
    # Cell bed elevations: the mean of the cell's four node elevations.
    zr = z[:, ::-1]
    cells = 0.25 * (zr[:-1, :-1] + zr[1:, :-1] + zr[:-1, 1:] + zr[1:, 1:])
    np.testing.assert_allclose(g.z_b, cells, rtol=0, atol=1e-12)
    # j = 0 is the left bank: its nodes lie left of (above) the right bank's.
    assert (g.y[:, 0] > g.y[:, -1]).all()


def test_j_from_the_left_bank_is_kept(tmp_path):
    x, y, z = bent_reach()
    x, y, z = x[:, ::-1].copy(), y[:, ::-1].copy(), z[:, ::-1].copy()
    path = tmp_path / "left.cgn"
    write_iric(path, x, y, z)
    g = dw.Grid.from_scene(scene(path))
    np.testing.assert_array_equal(g.x, x)
    np.testing.assert_array_equal(g.y, y)


def test_a_file_without_a_grid_is_refused_with_its_name(tmp_path):
    path = tmp_path / "empty.cgn"
    with h5py.File(path, "w") as f:
        node(f, "iRIC", "CGNSBase_t", [2.0, 2.0])
    with pytest.raises(dw.SceneError) as e:
        dw.Grid.from_scene(scene(path))
    assert "empty.cgn" in str(e.value) and "GridCoordinates" in str(e.value)
