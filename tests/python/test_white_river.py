"""The surveyed reach scenes/reach/white_river.toml from Python: the grid between the edges of
the surveyed channel of the West Fork White River, its bed from the shipped raster, and a short
part of the flood with logs."""

import json

import numpy as np

import driftwood as dw
from conftest import SCENES

SCENE = SCENES / "reach" / "white_river.toml"
BANKS = SCENES / "reach" / "white_river" / "banks.geojson"


def banks():
    features = json.loads(BANKS.read_text())["features"]
    return {f["properties"]["bank"]: np.array(f["geometry"]["coordinates"]) for f in features}


def distance_to(line, px, py):
    """Distance of each point (px, py) to the polyline `line` (n, 2)."""
    a, b = line[:-1], line[1:]
    d = b - a
    p = np.c_[px, py][:, None, :]
    t = np.clip(((p - a) * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    return np.hypot(*(p - a - t[..., None] * d).transpose(2, 0, 1)).min(axis=1)


def test_the_white_river_grid_lies_between_its_surveyed_banks():
    sim = dw.Simulation(dw.Scene(SCENE).with_overrides({"initial.spinup_s": 0.0}))
    g = sim.grid
    assert (g.ni, g.nj) == (334, 16)
    b = banks()
    # The grid's banks are the files' lines: j = 0 on the left bank, j = nj on the right, from
    # the upstream end (i = 0) to the downstream one.
    for j, name in ((0, "left"), (g.nj, "right")):
        line = b[name]
        assert distance_to(line, g.x[:, j], g.y[:, j]).max() < 0.05
        assert np.hypot(g.x[0, j] - line[0, 0], g.y[0, j] - line[0, 1]) < 1.0
        assert np.hypot(g.x[-1, j] - line[-1, 0], g.y[-1, j] - line[-1, 1]) < 1.0
    # The middle node row is off both banks.
    assert distance_to(b["left"], g.x[:, 8], g.y[:, 8]).min() > 15.0
    pts = np.vstack(list(b.values()))
    assert g.x.min() > pts[:, 0].min() - 1.0 and g.x.max() < pts[:, 0].max() + 1.0
    assert g.y.min() > pts[:, 1].min() - 1.0 and g.y.max() < pts[:, 1].max() + 1.0
    # 1 km of channel, 46 m between the banks on average.
    assert 990.0 < g.area.sum() / 46.2 < 1010.0
    # Every cell's bed from the surveyed raster (279.91 .. 287.14 m in the crop).
    assert 279.9 <= g.z_b.min() and g.z_b.max() <= 287.2 and np.ptp(g.z_b) > 4.0


def test_a_short_flood_carries_the_logs_downstream_towards_the_bridge():
    sim = dw.Simulation(dw.Scene(SCENE).with_overrides({"initial.spinup_s": 120.0}))
    assert sim.n_logs == 60
    g = sim.grid

    def downstream():
        """Each log's unit vector downstream: along the grid's rows at its cell."""
        t = []
        for x, y, _ in sim.log_pose:
            i, j = g.locate(x, y)
            k = min(i, g.ni - 2)
            d = np.array([g.xc[k + 1, j] - g.xc[k, j], g.yc[k + 1, j] - g.yc[k, j]])
            t.append(d / np.hypot(*d))
        return np.array(t)

    def water_downstream(t):
        """The water's velocity downstream at each log's cell."""
        cells = [g.locate(x, y) for x, y, _ in sim.log_pose]
        return np.array([sim.u[i, j] * a + sim.v[i, j] * b for (i, j), (a, b) in zip(cells, t)])

    p0, t0, time0 = sim.log_pose[:, :2].copy(), downstream(), sim.time
    w0 = water_downstream(t0)
    v0 = sim.volume
    sim.step(150)
    assert sim.steps == 150 and sim.time - time0 > 5.0
    assert np.isfinite(sim.h).all() and sim.h.min() >= 0.0
    assert abs(sim.mass_error) < 1e-12 and sim.volume > 0.5 * v0
    # The logs drift downstream with the water, none back upstream: on average at least half
    # the distance the water at them covers.
    advance = ((sim.log_pose[:, :2] - p0) * t0).sum(axis=1)
    water = 0.5 * (w0 + water_downstream(t0)) * (sim.time - time0)
    assert water.mean() > 1.0, water
    assert advance.mean() > 0.5 * water.mean(), (advance, water)
    assert advance.min() > -0.5, advance
