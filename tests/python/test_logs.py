"""Driftwood through Python: a log relaxing to the flow velocity (the drag ODE)."""

import numpy as np
import pytest

import driftwood as dw
from conftest import UNIFORM

# The paper's log: 10 m × 0.2 m, σ/ρ = 0.7; C_D = 1, C_M = 0.5, A₂ = π/4, A₃ = π/6 (defaults).
D, SIGMA, CD, CM = 0.2, 0.7, 1.0, 0.5


def one_log_in_uniform_flow():
    scene = dw.Scene(UNIFORM).to_dict()
    scene["time"]["end_s"] = 30.0
    scene["driftwood"] = {
        "seed": 3,
        "classes": [{"name": "stem", "length_m": 10.0, "diameter_m": D, "density_ratio": SIGMA}],
        "supply": [{"class": "stem", "count": 1, "s_from_m": 480.0, "s_to_m": 520.0, "n_from_m": -3.0, "n_to_m": 3.0, "orientation": "along_flow"}],
    }
    # The paper's eqs. 1-2 (isotropic drag, depth-averaged velocity, no forces beyond them),
    # whose drag ODE the test solves in closed form.
    scene["dem"] = {
        "drag": "isotropic",
        "floating_velocity": "depth_averaged",
        "surface_slope_force": False,
        "fluid_acceleration_force": False,
    }
    return dw.Simulation(scene)


def test_log_relaxes_to_the_flow_velocity():
    sim = one_log_in_uniform_flow()
    assert sim.n_logs == 1 and sim.log_classes == ["stem"]
    assert dw.LOG_STATES[sim.log_state[0]] == "floating"
    assert sim.log_pose.shape == sim.log_velocity.shape == (1, 3)
    first = sim.log_first_element
    assert first[0] == 0 and sim.log_elements.shape == (first[1], 2)
    # Supplied at the local flow velocity; the flow there is uniform.
    x, y, _ = sim.log_pose[0]
    i, j = sim.grid.locate(x, y)
    u_flow = sim.u[i, j]
    assert sim.log_velocity[0, 0] == pytest.approx(u_flow, rel=1e-3)

    # Stop it, then let the water take it again: dv/dt = k |u − v| (u − v) with
    # k = ½ C_D A₂ d² / ((σ/ρ + C_M) A₃ d³), so from rest v(t) = u − u / (1 + k u t).
    sim.set_log_velocity(0, 0.0, 0.0)
    assert sim.log_velocity[0].tolist() == [0.0, 0.0, 0.0]
    k = 0.5 * CD * (np.pi / 4) / ((SIGMA + CM) * (np.pi / 6) * D)
    t0 = sim.time
    times, speeds = [], []
    while sim.time - t0 < 2.0:  # about 20 drag times τ = 1/(k u) ≈ 0.1 s
        sim.step()
        times.append(sim.time - t0)
        speeds.append(sim.log_velocity[0, 0])
    t, v = np.array(times), np.array(speeds)
    exact = u_flow - u_flow / (1.0 + k * u_flow * t)
    assert np.abs(v - exact).max() < 0.005 * u_flow, np.c_[t, v, exact]  # observed: 0.1 %
    assert abs(sim.log_velocity[0, 1]) < 0.01 * u_flow
    assert v[-1] > 0.93 * u_flow and np.all(np.diff(v) > 0)  # no overshoot, monotone
    assert dw.LOG_STATES[sim.log_state[0]] == "floating"


def test_log_arrays_are_in_the_output(tmp_path):
    import h5py

    sim = one_log_in_uniform_flow()
    sim.step(3)
    path = tmp_path / "logs.h5"
    sim.write(path)
    with h5py.File(path, "r") as f:
        assert f["logs"].attrs["n_logs"] == 1
        np.testing.assert_array_equal(f["logs/x"][0], sim.log_pose[:, 0])
        np.testing.assert_array_equal(f["logs/theta"][0], sim.log_pose[:, 2])
        np.testing.assert_array_equal(f["logs/vx"][0], sim.log_velocity[:, 0])
        np.testing.assert_array_equal(f["logs/state"][0], sim.log_state)
        np.testing.assert_array_equal(f["logs/elements"][0], sim.log_elements)
        np.testing.assert_array_equal(f["logs/first_element"][()], sim.log_first_element)
        assert f["diagnostics/logs_floating"][0] == sim.diagnostics_now["logs_floating"] == 1
    assert "1 logs" in repr(sim)


def test_set_log_velocity_errors():
    sim = one_log_in_uniform_flow()
    with pytest.raises(dw.ArgumentError):
        sim.set_log_velocity(5, 0.0, 0.0)
    plain = dw.Simulation(UNIFORM)
    with pytest.raises(dw.ArgumentError, match="no driftwood"):
        plain.set_log_velocity(0, 0.0, 0.0)


def test_reference_run_without_logs_gives_the_backwater():
    sim = one_log_in_uniform_flow()
    sim.step(20)
    s, level = sim.centreline_profile()
    s_ref, level_ref = sim.centreline_profile(reference=True)
    np.testing.assert_array_equal(s, s_ref)
    # One floating log drifting at the flow speed barely touches the water: the two levels
    # agree to well under a millimetre, but they are two runs, not one array twice.
    assert np.nanmax(np.abs(level - level_ref)) < 1e-3
    d = sim.diagnostics_now
    assert d["backwater_rise"] == pytest.approx(np.nanmax(level - level_ref), abs=1e-12)
    assert sim.diagnostics_units["backwater_rise"] == "m"
    plain = dw.Simulation(UNIFORM)
    assert "backwater_rise" not in plain.diagnostics_now
    with pytest.raises(dw.ArgumentError, match="backwater_reference"):
        plain.centreline_profile(reference=True)
