"""driftwood.plot: each helper draws on the given Axes (or a new one) and returns it, with
the artists, limits and labels of what it shows (Agg backend, nothing on screen)."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PathCollection, QuadMesh  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

import driftwood as dw  # noqa: E402
from conftest import SCENES  # noqa: E402

PAIR = SCENES / "tests" / "pier_pair_small.toml"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """The small pier pair with a tree zone and the backwater reference, run 10 s with output."""
    scene = dw.Scene(PAIR).with_overrides(
        {
            "time.end_s": 10.0,
            "output.backwater_reference": True,
            "trees": [{"s_from_m": 28.0, "s_to_m": 36.0, "n_from_m": 2.0, "n_to_m": 5.0,
                       "stem_diameter_m": 0.1, "density_per_m2": 0.5}],
        }
    )
    sim = dw.Simulation(scene)
    path = tmp_path_factory.mktemp("plot") / "pair.h5"
    with sim.output(path):
        sim.run()
    return sim, path


def test_plan_view_draws_field_piers_trees_and_logs(run):
    sim, _ = run
    fig, ax = plt.subplots()
    assert dw.plot.plan_view(sim, "speed", ax=ax) is ax
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    np.testing.assert_allclose(mesh.get_array().reshape(sim.shape), np.hypot(sim.u, sim.v))
    polygons = [p for p in ax.patches if isinstance(p, Polygon)]
    piers = [p for p in polygons if p.get_facecolor()[:3] == (0.0, 0.0, 0.0)]
    assert len(piers) == 2
    for p, pier in zip(piers, sim.piers):  # each outline around its pier's centre, of its size
        xy = p.get_xy()[:-1]  # closed: the first vertex again at the end
        assert xy[:, 0].mean() == pytest.approx(pier["x"], abs=1e-9)
        assert np.ptp(xy[:, 1]) == pytest.approx(pier["width"], rel=1e-9)
    trees = [p for p in polygons if not p.get_fill()]
    assert len(trees) == 1 and trees[0].get_xy()[:, 0].min() == pytest.approx(28.0, abs=1e-6)
    scatters = [c for c in ax.collections if isinstance(c, PathCollection)]
    drawn = sum(len(c.get_offsets()) for c in scatters)
    assert drawn == len(sim.log_elements) > 0  # the one log, supplied and not passed
    labels = ax.get_legend_handles_labels()[1]
    assert "piers" in labels and "trees" in labels and any(l.startswith("logs ") for l in labels)
    assert ax.get_xlim() == (sim.x.min(), sim.x.max()) and ax.get_ylim() == (sim.y.min(), sim.y.max())
    assert ax.get_xlabel() == "x [m]" and ax.get_aspect() == 1.0
    assert fig.axes[-1].get_ylabel() == "speed |u| [m/s]"  # the colour bar
    plt.close(fig)


def test_plan_view_makes_its_own_axes_and_rejects_a_bad_field(run):
    sim, _ = run
    ax = dw.plot.plan_view(sim, sim.z_b, logs=False, piers=False, trees=False, colorbar=False)
    assert not ax.patches and len(ax.collections) == 1
    plt.close(ax.figure)
    with pytest.raises(dw.ArgumentError, match="wind"):
        dw.plot.plan_view(sim, "wind")
    with pytest.raises(dw.ArgumentError, match="cell shape"):
        dw.plot.plan_view(sim, np.zeros((3, 3)))


def test_accumulation_from_a_simulation_and_from_its_file_agree(run):
    sim, path = run
    fig, ax = plt.subplots()
    assert dw.plot.accumulation(sim, ax=ax, label="sim") is ax
    dw.plot.accumulation(path, ax=ax, label="file")
    a, b = ax.get_lines()
    df = sim.diagnostics()
    np.testing.assert_array_equal(a.get_xdata(), df.index.to_numpy())
    np.testing.assert_array_equal(a.get_ydata(), df["accumulation_rate"].to_numpy())
    np.testing.assert_array_equal(a.get_ydata(), b.get_ydata())
    assert ax.get_ylim() == (0.0, 1.0) and ax.get_xlabel() == "time [s]"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["sim", "file"]
    plt.close(fig)


def test_centreline_profile_with_its_reference(run):
    sim, path = run
    ax = dw.plot.centreline_profile(sim)
    solid, dashed = ax.get_lines()
    s, level = sim.centreline_profile()
    np.testing.assert_array_equal(solid.get_xdata(), s)
    np.testing.assert_array_equal(solid.get_ydata(), level)
    np.testing.assert_array_equal(dashed.get_ydata(), sim.centreline_profile(reference=True)[1])
    assert dashed.get_linestyle() == "--"
    from_file = dw.plot.centreline_profile(path)
    np.testing.assert_allclose(from_file.get_lines()[0].get_ydata(), level, equal_nan=True)
    assert len(from_file.get_lines()) == 2
    plt.close("all")


def test_trapping_probability_returns_axes_with_intervals(tmp_path):
    import pandas as pd

    p = pd.DataFrame(
        {"L": [2.0, 4.0, 6.0], "trap_probability": [0.1, 0.5, 0.9], "ci_low": [0.0, 0.3, 0.7],
         "ci_high": [0.3, 0.7, 1.0], "confidence": [0.95] * 3}
    )
    p.attrs["parameters"] = ["L"]
    fig, ax = plt.subplots()
    assert dw.plot_trapping_probability(p, x="L", ax=ax, title="t") is ax
    (curve,) = ax.containers  # the errorbar: data line, caps, bars
    line, _, (bars,) = curve.lines
    np.testing.assert_array_equal(line.get_xdata(), [2.0, 4.0, 6.0])
    np.testing.assert_array_equal(line.get_ydata(), [0.1, 0.5, 0.9])
    low_high = np.array([seg[:, 1] for seg in bars.get_segments()])
    np.testing.assert_allclose(low_high, [[0.0, 0.3], [0.3, 0.7], [0.7, 1.0]])
    assert ax.get_ylabel().startswith("trapping probability") and ax.get_title() == "t"
    png = tmp_path / "p.png"
    dw.plot_trapping_probability(p, x="L", path=png)
    assert png.read_bytes()[1:4] == b"PNG"
    plt.close("all")
