"""Validation before any run: ``Scene.validate()`` makes the checks of ``Simulation()`` that
need no flow, ``with_override`` validates its result."""

import pytest

import driftwood as dw
from conftest import UNIFORM

GOOD = UNIFORM.read_text()


def test_validate_raises_what_simulation_raises_without_building_it():
    for old, new, key in [
        ("[flow]", "[flow]\ncfl = 2.0", "flow.cfl"),
        ("manning_n = 0.04", "manning_n = nan", "flow.manning_n"),
        ("width_m = 50.0", "width_m = -5.0", "grid.width_m"),
    ]:
        assert old in GOOD, old
        scene = dw.Scene.from_toml(GOOD.replace(old, new, 1), name="bad.toml")  # parses
        with pytest.raises(dw.SceneError) as checked:
            scene.validate()
        with pytest.raises(dw.SceneError) as built:
            dw.Simulation(scene)
        assert checked.value.key == built.value.key == key, str(checked.value)
        assert str(checked.value) == str(built.value)
        assert checked.value.line == built.value.line > 0
    assert dw.Scene(UNIFORM).validate() is None


def test_validate_checks_the_run_control_too():
    text = GOOD.replace("interval_s = 60.0", "interval_s = 60.0\ncheckpoint_interval_min = -1.0")
    scene = dw.Scene.from_toml(text)
    with pytest.raises(dw.SceneError) as info:
        scene.validate()
    assert info.value.key == "output.checkpoint_interval_min"


def test_with_override_validates_its_result():
    scene = dw.Scene(UNIFORM)
    with pytest.raises(dw.SceneError) as info:
        scene.with_override("boundaries.upstream.discharge_m3s", -1)
    assert info.value.key == "boundaries.upstream.discharge_m3s"
    with pytest.raises(dw.SceneError) as info:
        scene.with_overrides({"time.end_s": 10.0, "flow.cfl": 2.0})
    assert info.value.key == "flow.cfl"
    # a good override still gives the scene
    assert scene.with_override("time.end_s", 10.0).end_time == 10.0
