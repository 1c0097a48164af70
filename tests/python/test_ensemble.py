"""Ensembles from Python: one row per point and seed, failed runs in their rows, the same
rows on a Dask cluster as in one local call, trapping probability with the Wilson interval,
the PNG."""

from __future__ import annotations

import math
import pickle

import pytest

import driftwood as dw
from conftest import SCENES

PAIR = SCENES / "tests" / "pier_pair_small.toml"
LENGTH = "driftwood.classes[0].length_m"


def _scene(end_s: float = 15.0):
    return dw.Scene(PAIR).with_override("time.end_s", end_s)


def test_a_sweep_gives_one_row_per_point_and_seed():
    runs = dw.ensemble(_scene(4.0), seeds=3, first_seed=7, sweep={LENGTH: [1.0, 4.0]})
    assert list(runs.columns[:2]) == [LENGTH, "seed"]
    assert runs.attrs["parameters"] == [LENGTH]
    assert len(runs) == 6
    assert list(runs[LENGTH]) == [1.0, 1.0, 1.0, 4.0, 4.0, 4.0]
    assert list(runs["seed"]) == [7, 8, 9, 7, 8, 9]
    assert runs["error"].isna().all(), runs["error"].tolist()
    assert (runs["logs_supplied"] == 1).all()
    assert (runs["simulated_s"] == 4.0).all()
    assert (runs["wall_s"] > 0).all()
    # Points that change together, combined with the sweep: 2 x 2 points, 1 seed.
    both = dw.ensemble(
        _scene(1.0),
        seeds=1,
        sweep={LENGTH: [1.0, 2.0]},
        points=[{"piers[0].n_m": -1.5, "piers[1].n_m": 1.5}, {"piers[0].n_m": -2.0, "piers[1].n_m": 2.0}],
    )
    assert len(both) == 4
    assert list(both.columns[:3]) == [LENGTH, "piers[0].n_m", "piers[1].n_m"]
    assert list(both["piers[1].n_m"]) == [1.5, 2.0, 1.5, 2.0]
    ds = dw.ensemble(_scene(1.0), seeds=2, sweep={LENGTH: [1.0, 2.0]}, output="xarray")
    assert dict(ds.sizes) == {LENGTH: 2, "seed": 2}
    assert ds["logs_supplied"].values.tolist() == [[1.0, 1.0], [1.0, 1.0]]
    # The probability table from a Dataset is the one from the same runs as a DataFrame.
    from_ds = dw.trapping_probability(ds)
    assert list(from_ds[LENGTH]) == [1.0, 2.0]
    assert list(from_ds["runs"]) == [2, 2] and list(from_ds["logs_supplied"]) == [2.0, 2.0]


def test_every_point_is_checked_before_the_first_run(capfd):
    for sweep, error, key in [
        ({LENGTH: [2.0, -1.0]}, dw.SceneError, LENGTH),  # a bad value at the second point
        ({LENGTH: [2.0, "long"]}, dw.SceneError, LENGTH),  # a wrong type
        ({"driftwood.clases[0].length_m": [2.0]}, dw.SceneError, "clases"),  # a mistyped key
    ]:
        with pytest.raises(error) as info:
            dw.ensemble(_scene(2.0), seeds=2, sweep=sweep, progress=True)
        assert key in str(info.value), str(info.value)
        # named as Python gave it, not as a command-line option
        assert "--set" not in str(info.value) and "with_override" in str(info.value), str(info.value)
        assert "runs done" not in capfd.readouterr().err, "nothing runs"
    with pytest.raises(dw.ArgumentError, match=r"\[driftwood\]"):
        dw.ensemble(dw.Scene(SCENES / "verification" / "uniform_straight.toml"), seeds=2)


def test_failed_runs_count_in_the_probability_table():
    runs = dw.ensemble(_scene(2.0), seeds=2, sweep={LENGTH: [2.0, 3.0]})
    assert runs["error"].isna().all()
    failed = runs[LENGTH] == 3.0
    runs.loc[failed, "error"] = "a run that failed"
    runs.loc[failed, ["logs_supplied", "logs_trapped"]] = float("nan")
    p = dw.trapping_probability(runs)
    assert list(p["failed"]) == [0, 2]
    assert math.isnan(p["trap_probability"].iloc[1])


def test_bad_arguments_raise_argument_error_naming_them():
    for kwargs, word in [
        ({"output": "csv"}, "output"),
        ({"seeds": 0}, "seeds"),
        ({"sweep": {LENGTH: 2.0}}, LENGTH),
        ({"sweep": {LENGTH: [1.0]}, "points": [{LENGTH: 2.0}]}, "also in sweep"),
    ]:
        with pytest.raises(dw.ArgumentError, match=word.replace("[", r"\[").replace("]", r"\]")):
            dw.ensemble(_scene(1.0), **kwargs)


def test_trapping_probability_and_its_interval_come_from_the_runs(tmp_path):
    runs = dw.ensemble(_scene(), seeds=6, sweep={LENGTH: [1.0, 4.0]})
    assert runs["error"].isna().all(), runs["error"].tolist()
    p = dw.trapping_probability(runs, confidence=0.9)
    assert list(p[LENGTH]) == [1.0, 4.0]
    for _, row in p.iterrows():
        mine = runs[runs[LENGTH] == row[LENGTH]]
        trapped = mine["logs_trapped"].sum()
        assert row["runs"] == 6 and row["logs_supplied"] == 6
        assert row["logs_trapped"] == trapped
        assert row["trap_probability"] == pytest.approx(trapped / 6, abs=1e-15)
        assert (row["ci_low"], row["ci_high"]) == dw._core.wilson_interval(trapped, 6, 0.9)
        assert row["ci_low"] <= row["trap_probability"] <= row["ci_high"]
    # The short log goes through the 2 m gap; the 4 m one is held across it at least once.
    assert p["logs_trapped"].iloc[0] == 0
    assert p["logs_trapped"].iloc[1] >= 1
    # Known Wilson values (95 %): 0 of 10 -> [0, 0.2775], 5 of 10 -> [0.2366, 0.7634].
    assert dw._core.wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert dw._core.wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    p["L/B"] = p[LENGTH] / 2.0
    png = tmp_path / "p.png"
    dw.plot_trapping_probability(p, x="L/B", path=png, title="test")
    assert png.read_bytes()[1:4] == b"PNG"
    with pytest.raises(dw.ArgumentError, match="nope"):
        dw.plot_trapping_probability(p, x="nope", path=png)


def test_a_scene_pickles_to_the_same_scene():
    s = _scene()
    t = pickle.loads(pickle.dumps(s))
    assert (t.text, t.source, t.base_dir) == (s.text, s.source, s.base_dir)


def test_a_dask_cluster_gives_exactly_the_rows_of_the_serial_run():
    distributed = pytest.importorskip("distributed")
    scene = _scene()
    sweep = {LENGTH: [1.0, 4.0, 2.0]}
    serial = dw.ensemble(scene, seeds=3, sweep=sweep)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        remote = dw.ensemble(scene, seeds=3, sweep=sweep, client=client, runs_per_task=2)
        pids = set(client.run(lambda: __import__("os").getpid()).values())
    assert len(pids) == 2
    assert len(remote) == len(serial) == 9
    keep = [c for c in serial.columns if c not in ("wall_s", "spinup_wall_s")]
    for c in keep:
        a, b = serial[c].tolist(), remote[c].tolist()
        same = [x == y or (isinstance(x, float) and math.isnan(x) and math.isnan(y)) for x, y in zip(a, b)]
        assert all(same), (c, a, b)
    assert serial["error"].isna().all()
    assert serial["logs_trapped"].sum() >= 1


def _ensemble_interrupted_after(seconds, scene, seeds):
    """Runs an ensemble that Ctrl-C (SIGINT to the main thread) hits after `seconds`; asserts
    KeyboardInterrupt and returns the wall time until it came."""
    import _thread
    import threading
    import time

    timer = threading.Timer(seconds, _thread.interrupt_main)
    started = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            dw.ensemble(scene, seeds=seeds)
    finally:
        timer.cancel()
    return time.monotonic() - started


def test_ctrl_c_stops_an_ensemble_with_keyboard_interrupt():
    # Four runs of 20000 simulated seconds: minutes of work, stopped after 1 s.
    _ensemble_interrupted_after(1.0, _scene(20000.0), seeds=4)
    # The machinery is usable afterwards.
    again = dw.ensemble(_scene(1.0), seeds=1)
    assert again["error"].isna().all()


def test_ctrl_c_stops_the_shared_spin_up_of_an_ensemble():
    # A spin-up of 10^7 s to a tolerance it never meets: hours, stopped after 1 s. The paper
    # meander (5,600 cells): the small pier-pair channel can reach a bitwise steady state
    # (max |dh/dt| = 0) within the second, and then the ensemble ends before Ctrl-C comes.
    scene = dw.Scene(SCENES / "paper" / "meander_piers.toml").with_override("time.end_s", 1.0)
    scene = scene.with_override("initial.spinup_s", 1e7)
    scene = scene.with_override("initial.spinup_tolerance_ms", 1e-300)
    assert _ensemble_interrupted_after(1.0, scene, seeds=2) < 10.0
