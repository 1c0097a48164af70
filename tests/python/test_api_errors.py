"""The API raises DriftwoodError subclasses naming the argument, never a bare TypeError,
OverflowError or RuntimeError; threads as an argument; the progress of a run."""

import io
import re

import numpy as np
import pytest

import driftwood as dw
from conftest import SCENES, UNIFORM

PAIR = SCENES / "tests" / "pier_pair_small.toml"


@pytest.fixture
def sim(short_scene):
    return dw.Simulation(short_scene)


@pytest.mark.parametrize("n", [-1, 1.5, "2", 2**70])
def test_step_with_a_bad_count_is_an_argument_error(sim, n):
    with pytest.raises(dw.ArgumentError) as info:
        sim.step(n)
    assert info.value.name == "n" and "≥ 0" in info.value.allowed
    assert sim.steps == 0


def test_set_log_velocity_with_a_bad_index_or_velocity():
    sim = dw.Simulation(dw.Scene(PAIR).with_override("time.end_s", 2.0))
    sim.step()
    for log, v, name in [(-1, 0.0, "log"), (2**70, 0.0, "log"), (5, 0.0, "log"), ("0", 0.0, "log"), (0, "fast", "vx")]:
        with pytest.raises(dw.ArgumentError) as info:
            sim.set_log_velocity(log, v, 0.0)
        assert info.value.name == name, (log, v)
    sim.set_log_velocity(0, 0.5, -0.25)
    np.testing.assert_array_equal(sim.log_velocity[0], [0.5, -0.25, 0.0])


def test_run_until_a_time_that_has_passed_raises(sim):
    sim.run(until=30.0)
    with pytest.raises(dw.ArgumentError) as info:
        sim.run(until=10.0)
    assert info.value.name == "until" and "passed" in info.value.allowed
    assert sim.time == 30.0
    assert sim.run(until=30.0).simulated_time == 30.0  # now is not in the past


def test_threads_as_an_argument_give_the_same_run(short_scene):
    one = dw.Simulation(short_scene, threads=1)
    two = dw.Simulation(short_scene, threads=2)
    one.step(20)
    two.step(20)
    np.testing.assert_array_equal(one.h, two.h)
    np.testing.assert_array_equal(one.hu, two.hu)
    for bad in [0, -2, "many", 1.5]:
        with pytest.raises(dw.ArgumentError) as info:
            dw.Simulation(short_scene, threads=bad)
        assert info.value.name == "threads"


def test_the_end_of_a_run_is_reported_once(short_scene):
    sim = dw.Simulation(short_scene)
    seen = []
    sim.run(progress=lambda p: seen.append((p.time, p.steps, p.run_steps)))
    assert seen[-1][0] == sim.end_time
    ends = [s for s in seen if s[0] == sim.end_time]
    assert len(ends) == 1, seen[-3:]
    steps = [s[1] for s in seen]
    assert steps == sorted(set(steps))  # every report is a new state
    assert seen[-1][2] == sim.steps  # steps of this run


def test_the_text_bar_gives_a_rate_from_its_first_line(short_scene):
    from driftwood._progress import TextBar

    sim = dw.Simulation(short_scene)
    out = io.StringIO()
    sim.run(progress=TextBar(out))
    lines = out.getvalue().splitlines()
    assert lines and lines[-1].startswith(f"t = {sim.end_time:.2f} / {sim.end_time:.2f} s")
    for line in lines:
        rate = re.search(r"  (\d+) steps/s  ", line)
        assert rate and int(rate.group(1)) > 0, line


def test_piers_and_trees_say_their_model_and_shape():
    scene = dw.Scene(UNIFORM).with_overrides(
        {
            "piers": [
                {"s_m": 400.0, "n_m": 10.0, "width_m": 2.0, "length_m": 6.0},
                {"s_m": 400.0, "n_m": -10.0, "width_m": 2.0, "length_m": 6.0, "shape": "round_nosed"},
            ],
            "trees": [
                {"s_from_m": 600.0, "s_to_m": 700.0, "n_from_m": 15.0, "n_to_m": 25.0,
                 "stem_diameter_m": 0.1, "density_per_m2": 0.5},
            ],
            "time.end_s": 10.0,
        }
    )
    sim = dw.Simulation(scene)
    assert [(p["model"], p["shape"]) for p in sim.piers] == [("drag", "rectangular"), ("drag", "round_nosed")]
    assert sim.piers[1]["n"] == -10.0 and sim.piers[1]["length"] == 6.0
    (t,) = sim.trees
    assert (t["s_from"], t["s_to"], t["n_from"], t["n_to"]) == (600.0, 700.0, 15.0, 25.0)
    assert (t["stem_diameter"], t["density"]) == (0.1, 0.5)


def test_resume_is_reachable_from_python():
    assert callable(dw.Simulation.resume)
    with pytest.raises(dw.OutputError):
        dw.Simulation.resume(UNIFORM, "/nonexistent/run.h5")


def test_a_simulation_is_not_pickled_or_copied_but_says_what_to_do(sim):
    import copy
    import pickle

    for f in (pickle.dumps, copy.copy, copy.deepcopy):
        with pytest.raises(dw.ArgumentError, match="resume") as info:
            f(sim)
        assert info.value.name == "Simulation"
    again = dw.Simulation(pickle.loads(pickle.dumps(sim.scene)))
    assert again.shape == sim.shape
