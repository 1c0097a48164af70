"""Scene errors: the CLI's checks and messages, with key, line and file on the exception."""

import pytest

import driftwood as dw
from conftest import UNIFORM

GOOD = UNIFORM.read_text()


def write(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def line_of(text, needle):
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


def file_error(tmp_path, text, build):
    """The SceneError of `build` on a file holding `text`, and the file."""
    path = write(tmp_path, text)
    with pytest.raises(dw.SceneError) as info:
        build(path)
    return info.value, path


def assert_cli_says(cli, path, e):
    """`driftwood check` fails on `path` with exit 2 and the one-line message of `e`."""
    result = cli("check", str(path), check=False)
    assert result.returncode == 2
    assert result.stderr.strip() == f"driftwood: error: {e}"


def test_bad_value_names_key_and_line_like_the_cli(tmp_path, cli):
    text = GOOD.replace("width_m = 50.0", "width_m = -5.0")
    e, path = file_error(tmp_path, text, dw.Simulation)
    assert e.key == "grid.width_m"
    assert e.line == line_of(text, "width_m = -5.0")
    assert e.file == str(path)
    assert e.value == "-5" and "> 0" in e.allowed
    # The same one-line message as `driftwood check`.
    assert_cli_says(cli, path, e)


def test_unknown_key_names_key_value_allowed_and_the_nearest_key(tmp_path, cli):
    text = GOOD.replace("cells_across = 10", "cells_across = 10\ncells_acros = 12")
    e, path = file_error(tmp_path, text, dw.Scene)
    assert e.line == line_of(text, "cells_acros = 12")
    assert (e.key, e.value) == ("grid.cells_acros", "12")
    assert e.allowed.startswith("an unknown key; did you mean `grid.cells_across`?"), e.allowed
    assert "cells_along" in e.allowed and "width_m" in e.allowed  # what [grid] takes
    # the CLI prints the same line
    assert_cli_says(cli, path, e)


@pytest.mark.parametrize(
    "key, value, allowed",
    [
        ("time.end", 1.0, "did you mean `time.end_s`?"),
        ("piers", [{"s_m": 500.0, "n_m": 0.0, "widht_m": 2.0}], "did you mean `piers[0].width_m`?"),
        ("grid.kind", "strait", "(did you mean `straight`?)"),
        ("time.end_s", "long", "a number, not a string"),
        ("grid.cells_along", 2.5, "a whole number ≥ 0, not a number"),
    ],
)
def test_every_schema_error_has_key_value_and_allowed(key, value, allowed):
    with pytest.raises(dw.SceneError) as info:
        dw.Scene(UNIFORM).with_override(key, value)
    e = info.value
    assert e.key is not None and e.key.startswith(key.split("[")[0]), e
    assert e.value is not None and e.allowed is not None, e
    assert allowed in e.allowed, e
    assert f"`{e.key}` = {e.value}: {e.allowed}" in str(e)


def test_a_missing_table_is_required():
    text = "\n".join(l for l in GOOD.splitlines() if not l.startswith("end_s")) + "\n"
    with pytest.raises(dw.SceneError) as info:
        dw.Scene.from_toml(text)
    e = info.value
    assert (e.key, e.value, e.allowed) == ("time.end_s", "missing", "required"), e
    assert e.line == line_of(text, "[time]")


def test_toml_syntax_error(tmp_path):
    with pytest.raises(dw.SceneError) as info:
        dw.Scene.from_toml("[grid]\nkind = \n", name="inline")
    assert info.value.line == 2 and info.value.file == "inline"
    assert info.value.key is None  # not TOML: no key to name


def test_toml_text_for_a_path_says_from_toml():
    with pytest.raises(dw.ArgumentError, match=r"Scene\.from_toml") as info:
        dw.Scene(GOOD)
    assert info.value.name == "scene" and "title = " in info.value.value


def test_missing_value_for_a_combination_has_key(tmp_path):
    text = GOOD.replace('kind = "normal_depth"\n\n[boundaries.upstream]', 'kind = "depth"\n\n[boundaries.upstream]')
    with pytest.raises(dw.SceneError) as info:
        dw.Simulation(dw.Scene.from_toml(text))
    assert info.value.key == "initial.depth_m"
    assert "required" in info.value.allowed


def test_dict_scene_is_validated_the_same_way():
    scene = dw.Scene(UNIFORM).to_dict()
    assert scene["grid"]["cells_along"] == 100
    ok = dw.Scene.from_dict(scene)
    assert dw.Simulation(ok).shape == (100, 10)
    scene["flow"]["cfl"] = 1.5
    with pytest.raises(dw.SceneError) as info:
        dw.Simulation(scene)
    e = info.value
    assert e.key == "flow.cfl" and e.value == "1.5" and e.file == "<dict>"
    assert e.line is not None and "cfl = 1.5" in dw.Scene(scene).text.splitlines()[e.line - 1]
    scene["flow"]["cfl"] = [1, 2]
    with pytest.raises(dw.SceneError) as info:
        dw.Scene(scene)
    assert (info.value.key, info.value.value, info.value.allowed) == ("flow.cfl", "[1, 2]", "a number, not an array")
    scene["flow"]["cfl"] = object()
    with pytest.raises(dw.ArgumentError) as info:
        dw.Scene(scene)
    assert info.value.name == "flow.cfl"


def test_override_errors():
    scene = dw.Scene(UNIFORM)
    with pytest.raises(dw.SceneError) as info:
        dw.Simulation(scene.with_override("boundaries.upstream.discharge_m3s", -1))
    assert info.value.key == "boundaries.upstream.discharge_m3s"
    with pytest.raises(dw.SceneError, match="unknown key") as info:
        scene.with_override("time.end", 1.0)
    assert info.value.key == "time.end" and info.value.line is None


def test_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(dw.InputError) as info:
        dw.Scene(tmp_path / "nope.toml")
    assert info.value.path.endswith("nope.toml")
    assert isinstance(info.value, dw.DriftwoodError)


def test_blow_up_is_a_numerical_error_with_cell_and_time():
    scene = dw.Scene(UNIFORM).with_override("flow.max_speed_ms", 0.5)
    sim = dw.Simulation(scene)
    with pytest.raises(dw.NumericalError) as info:
        sim.run()
    e = info.value
    i, j = e.cell
    assert 0 <= i < 100 and 0 <= j < 10
    assert e.time >= 0 and "numerical failure" in str(e)
