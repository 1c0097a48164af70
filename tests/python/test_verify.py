"""driftwood.verify(): the rows of `driftwood verify` from Python (quick mode, two cases)."""

import math

import pytest

import driftwood as dw

COLUMNS = {
    "case",
    "scheme",
    "level",
    "resolution",
    "cells_or_elements",
    "steps",
    "wall_s",
    "l1",
    "linf",
    "order_l1",
    "order_linf",
    "extra",
}


def test_quick_rows_have_the_columns_and_errors_fall_for_smooth_cases():
    rows = dw.verify(quick=True, cases=["stoker", "thacker"])
    assert [r["case"] for r in rows] == ["stoker"] * 3 + ["thacker"] * 2
    for r in rows:
        assert COLUMNS <= set(r), set(r)
        assert r["steps"] > 0 and r["wall_s"] > 0 and r["cells_or_elements"] > 0
    for case in ("stoker", "thacker"):
        levels = [r for r in rows if r["case"] == case]
        assert [r["level"] for r in levels] == list(range(len(levels)))
        # doubling resolutions, falling errors, an order from the second level on
        for a, b in zip(levels, levels[1:]):
            assert b["resolution"] == 2 * a["resolution"]
            assert b["l1"] < 0.75 * a["l1"], (case, a["l1"], b["l1"])
            assert b["order_l1"] > 0.5
        assert math.isnan(levels[0]["order_l1"])
    assert all("front_cells" in r["extra"] for r in rows if r["case"] == "stoker")


def test_unknown_case_is_an_argument_error_naming_the_valid_cases():
    with pytest.raises(dw.ArgumentError) as err:
        dw.verify(quick=True, cases=["stokr"])
    for name in dw.verify_cases():
        assert name in str(err.value)
    assert "macdonald" in dw.verify_cases()
