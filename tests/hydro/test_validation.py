"""The declarative configs' validation (hydro.validation): bounds in the fields, unknown keys refused, errors that
name the field's path, its value and the allowed range."""

from __future__ import annotations

import dataclasses
import math
from typing import Annotated

import pytest

from hydro.validation import Ends, Range, Span, bounds, build, check_range, config, schema


@config
class Inner:
    refresh_m: Annotated[float, Range(0.0, 5.0, lo_open=True)] = 1.0
    """Refresh distance, m."""
    follow_m: float = 0.5

    def __post_init__(self) -> None:
        check_range("inner.follow_m", self.follow_m, 0.0, self.refresh_m, hi_open=True)


@config
class Outer:
    dt_s: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.05
    """A time step, s."""
    count: Annotated[int, Range(1, 10)] = 2
    drag: tuple[Annotated[float, Range(0.0)], ...] = (1.0, 2.0)
    span_m: Annotated[Span, Ends(0.0, 5.0)] = (1.0, 2.0)
    inner: Inner = dataclasses.field(default_factory=Inner)
    inners: tuple[Inner, ...] = ()
    depth_m: Annotated[float, Range(0.0, math.inf, lo_open=True)] = math.inf
    height_m: Annotated[float, Range(0.0, 20.0, lo_open=True)] | None = None


@pytest.mark.parametrize(("data", "message"), [
    ({"dt_s": -1}, "dt_s = -1 is outside the allowed range (0, 1]"),
    ({"count": 11}, "count = 11 is outside the allowed range [1, 10]"),
    ({"drag": [1, -2]}, "drag = -2 is outside the allowed range [0, inf]"),
    ({"span_m": [1, 7]}, "span_m[1] = 7 is outside the allowed range [0, 5]"),
    ({"span_m": [3, 2]}, "span_m: [3, 2]: the low end must not exceed the high end"),
    ({"inner": {"refresh_m": 0}}, "inner.refresh_m = 0 is outside the allowed range (0, 5]"),
    ({"inners": [{}, {"refresh_m": 9}]}, "inners[1].refresh_m = 9 is outside the allowed range (0, 5]"),
    ({"inner": {"follow_m": 3}}, "inner.follow_m = 3 is outside the allowed range [0, 1)"),
    ({"height_m": 30}, "height_m = 30 is outside the allowed range (0, 20]"),
    ({"dt_s": float("nan")}, "dt_s = nan is outside the allowed range (0, 1]"),
    ({"dt_s": "fast"}, "dt_s = 'fast': input should be a valid number"),
    ({"bogus": 1, "bogus2": 2}, "demo: unknown key(s) ['bogus', 'bogus2']; allowed keys are ['count', 'depth_m', "
                                "'drag', 'dt_s', 'height_m', 'inner', 'inners', 'span_m']"),
    ({"inner": {"x": 1}}, "inner: unknown key(s) ['x']; allowed keys are ['follow_m', 'refresh_m']"),
    ([1, 2], "demo: expected a mapping of keys to values, got list"),
])
def test_errors_name_the_path_the_value_and_the_range(data, message):
    with pytest.raises(ValueError) as err:
        build(Outer, data, "demo")
    assert message in str(err.value)
    assert type(err.value) is ValueError  # the house's error, not pydantic's


def test_several_errors_are_all_reported():
    with pytest.raises(ValueError) as err:
        build(Outer, {"dt_s": 2, "count": 0}, "demo")
    assert str(err.value).startswith("demo: ") and "dt_s = 2" in str(err.value) and "count = 0" in str(err.value)


def test_values_are_converted_and_kept():
    cfg = build(Outer, {"drag": [3, 4], "span_m": 2.5, "count": 3.0, "depth_m": "inf"}, "demo")
    assert cfg.drag == (3.0, 4.0) and cfg.span_m == (2.5, 2.5) and cfg.count == 3 and cfg.depth_m == math.inf
    assert isinstance(cfg.count, int) and isinstance(cfg.drag, tuple)
    assert build(Outer, None, "demo") == Outer()
    for spelling in (".inf", "Inf", " .inf "):  # YAML's .inf quoted, as a case's to_dict writes it
        assert build(Outer, {"depth_m": spelling}, "demo").depth_m == math.inf


def test_a_null_section_means_its_defaults():
    cfg = build(Outer, {"inner": None, "drag": None, "height_m": None, "inners": [{}]}, "demo")
    assert cfg.inner == Inner() and cfg.drag == (1.0, 2.0) and cfg.height_m is None and cfg.inners[0] == Inner()
    with pytest.raises(ValueError, match="dt_s = None: input should be a valid number"):
        build(Outer, {"dt_s": None}, "demo")  # a number is not a section: null is a mistake


def test_configs_are_frozen_and_replace_revalidates():
    cfg = Outer()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.dt_s = 0.1  # type: ignore[misc]
    assert dataclasses.replace(cfg, dt_s=0.1).dt_s == 0.1
    with pytest.raises(ValueError, match="dt_s"):
        dataclasses.replace(cfg, dt_s=-0.1)


def test_bounds_are_read_back_from_the_declaration():
    assert bounds(Outer, ("dt_s",)) == (0.0, 1.0, True, False)
    assert bounds(Outer, ("inner", "refresh_m")) == (0.0, 5.0, True, False)
    assert bounds(Outer, ("span_m", 1)) == (0.0, 5.0, False, False)
    assert bounds(Outer, ("drag", 0)) == (0.0, math.inf, False, False)
    assert bounds(Outer, ("inner", "follow_m")) == (-math.inf, math.inf, False, False)


def test_the_schema_carries_the_bounds_the_docstrings_and_no_unknown_keys():
    s = schema(Outer)
    dt = s["properties"]["dt_s"]
    assert dt["exclusiveMinimum"] == 0.0 and dt["maximum"] == 1.0 and dt["description"] == "A time step, s."
    assert s["additionalProperties"] is False and s["$defs"]["Inner"]["additionalProperties"] is False
    ends = s["properties"]["span_m"]["prefixItems"]
    assert [(e["minimum"], e["maximum"]) for e in ends] == [(0.0, 5.0), (0.0, 5.0)]


def test_check_range_names_the_field_the_value_and_the_range():
    with pytest.raises(ValueError, match=r"^x_m = 3 is outside the allowed range \[0, 2\)$"):
        check_range("x_m", 3, 0.0, 2.0, hi_open=True)
    with pytest.raises(ValueError, match="x_m must be a number, got 'a'"):
        check_range("x_m", "a")
    assert check_range("x_m", 1, 0.0, 2.0) == 1.0
