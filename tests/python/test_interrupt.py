"""Ctrl-C stops a run between steps with KeyboardInterrupt and leaves the simulation usable;
long calls release the GIL."""

import _thread
import threading
import time

import numpy as np
import pytest

import driftwood as dw
from conftest import SCENES, UNIFORM


def bits(a):
    return np.ascontiguousarray(a).view(np.uint64)


def reference(end_s):
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", end_s))
    sim.run()
    return sim


def test_keyboard_interrupt_from_progress_callback_leaves_a_usable_simulation():
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 60.0))
    seen = []

    def progress(p):
        seen.append((p.time, p.steps))
        if p.time > 20.0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sim.run(progress=progress)
    t, steps = sim.time, sim.steps
    assert 20.0 < t < 60.0
    assert (t, steps) == seen[-1]  # stopped right after the step the callback saw
    # Still usable: one more step advances time by exactly that step.
    dt = sim.step()
    assert dt > 0 and sim.steps == steps + 1 and sim.time == t + dt
    # And the resumed run is bitwise the uninterrupted one.
    sim.run()
    ref = reference(60.0)
    assert sim.steps == ref.steps and sim.time == ref.time
    np.testing.assert_array_equal(bits(sim.h), bits(ref.h))
    np.testing.assert_array_equal(bits(sim.hu), bits(ref.hu))


def long_run():
    """Ten times the uniform-flow scene: far longer in wall time than the 0.3 s timers."""
    return dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 6000.0))


def test_ctrl_c_during_run_raises_keyboard_interrupt_within_a_step():
    sim = long_run()
    timer = threading.Timer(0.3, _thread.interrupt_main)  # what Ctrl-C does: SIGINT to main
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.run()
    stopped_after = time.monotonic() - started
    timer.join()
    assert stopped_after < 2.0, stopped_after
    assert 0.0 < sim.time < sim.end_time
    t, steps = sim.time, sim.steps
    sim.step(3)
    assert sim.steps == steps + 3 and sim.time > t
    assert abs(sim.mass_error) < 1e-10


def test_ctrl_c_during_many_steps():
    sim = long_run()
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sim.step(10**9)
    timer.join()
    assert 0 < sim.steps < 10**9
    assert 0.0 < sim.time < sim.end_time
    assert np.isfinite(sim.h).all()


def test_progress_returning_false_stops_without_error():
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 60.0))
    summary = sim.run(progress=lambda p: p.time < 10.0)
    assert summary.stopped and 10.0 <= sim.time < 60.0
    assert summary.simulated_time == sim.time and summary.steps == sim.steps
    summary = sim.run()
    assert not summary.stopped and sim.time == 60.0


def test_progress_callback_sees_advancing_time_and_can_read_the_simulation():
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 30.0))
    seen = []
    sim.run(progress=lambda p: seen.append((p.time, p.fraction, sim.h.mean())))
    times = [s[0] for s in seen]
    assert times == sorted(times) and times[-1] == 30.0 and seen[-1][1] == 1.0


def test_text_progress_bar(capsys):
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 10.0))
    sim.run(progress=True)
    err = capsys.readouterr().err
    assert "t = 10.00 / 10.00 s" in err and err.endswith("\n")


def test_run_releases_the_gil():
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 120.0))
    count = 0
    done = threading.Event()

    def spin():
        nonlocal count
        while not done.is_set():
            count += 1

    worker = threading.Thread(target=spin)
    worker.start()
    try:
        before = count
        sim.run()
        during = count - before
    finally:
        done.set()
        worker.join()
    # With the GIL held for the whole run the worker could not have counted at all.
    assert sim.time == sim.end_time and during > 10_000, during


def test_another_thread_reads_the_simulation_while_it_runs():
    # A run in a worker thread, watched from this one: every read waits for the step in
    # progress (no "Already borrowed"), sees a completed step, and the run is bitwise the same.
    sim = long_run()
    sim.end_time = 600.0
    errors = []

    def work():
        try:
            sim.run()
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    worker = threading.Thread(target=work)
    worker.start()
    seen = []
    while worker.is_alive():
        t, steps, h = sim.time, sim.steps, sim.h
        seen.append((t, steps))
        assert np.isfinite(h).all()
        time.sleep(0.005)
    worker.join()
    assert not errors, errors
    assert [s for s in seen] == sorted(seen)
    assert len({s[1] for s in seen}) >= 3, seen  # read at several steps during the run
    assert sim.time == 600.0
    ref = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 600.0))
    ref.run()
    assert sim.steps == ref.steps
    np.testing.assert_array_equal(bits(sim.h), bits(ref.h))


def test_run_until_and_end_time():
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 20.0))
    sim.run(until=5.0)
    assert sim.time == 5.0
    with pytest.raises(dw.ArgumentError) as info:
        sim.run(until=50.0)
    assert info.value.name == "until"
    sim.end_time = 50.0
    sim.run(until=50.0)
    assert sim.time == 50.0


def test_step_stops_at_the_end_time():
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 1.0))
    sim.step(1000)
    assert sim.time == 1.0 and sim.steps < 1000
    with pytest.raises(dw.ArgumentError, match="end_time"):
        sim.step()
    sim.end_time = 2.0
    sim.step()
    assert 1.0 < sim.time <= 2.0


def endless_spinup():
    """The meander channel with a spin-up of 10^7 s to a tolerance it never meets (the
    uniform-flow scene would: its depth does not change at all)."""
    return (
        dw.Scene(SCENES / "meander_channel.toml")
        .with_override("initial.spinup_s", 1e7)
        .with_override("initial.spinup_tolerance_ms", 1e-300)
    )


def test_ctrl_c_during_the_spin_up_of_a_new_simulation():
    timer = threading.Timer(0.5, _thread.interrupt_main)
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        dw.Simulation(endless_spinup())
    stopped_after = time.monotonic() - started
    timer.join()
    assert stopped_after < 5.0, stopped_after
    # Nothing is left running: a new simulation builds and runs.
    sim = dw.Simulation(dw.Scene(UNIFORM).with_override("time.end_s", 1.0))
    sim.run()
    assert sim.time == 1.0
