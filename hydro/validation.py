"""Validation shared by every configuration: declared bounds, known keys only, and errors that say what to mend.

Every YAML configuration (``configs/hydro``, ``configs/sim``, ``configs/env``, ``configs/calibration``) is a
frozen dataclass declared with :func:`config`: a pydantic v2 dataclass whose fields carry their bounds
(``Annotated[float, Range(0.0, 1.0, lo_open=True)]``), refuse unknown keys and take their docstrings as their
descriptions, so that one declaration gives the validation, the JSON Schema of ``configs/schema/`` (which editors
check YAML against as it is typed) and the documentation. Checks that relate fields to one another stay in the
class's ``__post_init__``.

:func:`build` reads plain data (as from YAML) into such a class and turns pydantic's report into the house's
words: the field's dotted path, its value and the allowed range (``damping.roll_pitch_damping_ratio = 5 is
outside the allowed range [0, 2]``), or the unknown key and the allowed ones. :func:`check_range` is the same
check for a function's arguments. :func:`read_mapping` reads a config file and :func:`deep_merge` lays a file over
the ``base:`` it extends, for every kind alike.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections import defaultdict
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, TypeVar

import annotated_types as at
import yaml
from pydantic import (
    AfterValidator,
    BeforeValidator,
    ConfigDict,
    Field,
    GetCoreSchemaHandler,
    TypeAdapter,
    ValidationError,
)
from pydantic.dataclasses import dataclass as pydantic_dataclass
from pydantic.fields import FieldInfo

T = TypeVar("T")

CONFIG = ConfigDict(extra="forbid", use_attribute_docstrings=True)
"""How every configuration class validates: unknown keys refused, docstrings kept (NaN fails every bound)."""


@typing.dataclass_transform(frozen_default=True, field_specifiers=(dataclasses.field, Field))
def config(cls: type[T]) -> type[T]:
    """Declare a frozen configuration dataclass validated by pydantic (bounds in its fields, no unknown keys)."""
    return typing.cast(type[T], pydantic_dataclass(frozen=True, config=CONFIG)(cls))


def Range(lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False,  # noqa: N802 (reads as a type)
          hi_open: bool = False) -> Any:
    """The field's allowed interval [lo, hi] (``lo_open``/``hi_open``: the bound itself excluded)."""
    kw: dict[str, float] = {}
    if lo > -math.inf:
        kw["gt" if lo_open else "ge"] = lo
    if hi < math.inf:
        kw["lt" if hi_open else "le"] = hi
    return Field(**kw)  # type: ignore[call-overload]


@dataclasses.dataclass(frozen=True)
class Ends:
    """The allowed interval [lo, hi] of every element of a tuple field (``Annotated[Span, Ends(0.0, 5.0)]``)."""

    lo: float = -math.inf
    hi: float = math.inf

    def __get_pydantic_core_schema__(self, source: Any, handler: GetCoreSchemaHandler) -> Any:
        schema = handler(source)
        inner = schema
        while inner.get("type") != "tuple" and "schema" in inner:
            inner = inner["schema"]
        for item in inner.get("items_schema", []):
            if self.lo > -math.inf:
                item["ge"] = self.lo
            if self.hi < math.inf:
                item["le"] = self.hi
        return schema


def _as_pair(v: Any) -> Any:
    return (v, v) if isinstance(v, int | float) and not isinstance(v, bool) else v


def _ordered(v: tuple[float, float]) -> tuple[float, float]:
    if v[0] > v[1]:
        raise ValueError(f"[{v[0]:g}, {v[1]:g}]: the low end must not exceed the high end")
    return v


Span = Annotated[tuple[float, float], BeforeValidator(_as_pair), AfterValidator(_ordered)]
"""A [low, high] range (one number v means [v, v]); its ends' bounds: ``Annotated[Span, Ends(lo, hi)]``."""


def check_range(name: str, value: float, lo: float = -math.inf, hi: float = math.inf,
                *, lo_open: bool = False, hi_open: bool = False) -> float:
    """Return ``value`` as float or raise ``ValueError`` naming the field, the value and the range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    bad_lo = v <= lo if lo_open else v < lo
    bad_hi = v >= hi if hi_open else v > hi
    if math.isnan(v) or bad_lo or bad_hi:
        raise ValueError(f"{name} = {v:g} is outside the allowed range {_interval(lo, hi, lo_open, hi_open)}")
    return v


def _interval(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    return f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"


def build(cls: type[T], data: Any, where: str) -> T:
    """``cls`` from plain data (``where``: what the data is, for the messages), or a ``ValueError`` saying why not."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ValueError(f"{where}: expected a mapping of keys to values, got {type(data).__name__}")
    try:
        return TypeAdapter(cls).validate_python(_yaml_spellings(cls, data))
    except ValidationError as err:
        raise ValueError(describe(err, cls, where)) from None


INFINITY_SPELLINGS = {".inf": math.inf, "inf": math.inf, "-.inf": -math.inf, "-inf": -math.inf}
"""Strings a float field reads as infinite: YAML's own, quoted (as a case's ``to_dict`` writes it), and JSON's."""


def _yaml_spellings(cls: Any, data: Any) -> Any:
    """``data`` as the fields of ``cls`` mean it: ``section: null`` dropped, ``".inf"`` in a float field infinite.

    YAML's empty ``water:`` means its defaults, as it always has. A section is a nested configuration or a list of
    them; a field that takes None keeps it.
    """
    tp = _strip(cls)
    if isinstance(data, list):
        args = [a for a in typing.get_args(tp) if a is not Ellipsis]
        return [_yaml_spellings(args[min(i, len(args) - 1)], x) for i, x in enumerate(data)] if args else data
    if tp is float and isinstance(data, str):
        return INFINITY_SPELLINGS.get(data.strip().lower(), data)
    fields = getattr(tp, "__pydantic_fields__", None)
    if not fields or not isinstance(data, dict):
        return data
    out = {}
    for k, v in data.items():
        info = fields.get(k)
        if info is None:
            out[k] = v  # an unknown key: left for the validator to name
        elif v is None and not _takes_none(info.annotation) and _is_section(info.annotation):
            continue
        else:
            out[k] = _yaml_spellings(info.annotation, v)
    return out


def _is_section(tp: Any) -> bool:
    tp = _strip(tp)
    return hasattr(tp, "__pydantic_fields__") or typing.get_origin(tp) is tuple


def _takes_none(tp: Any) -> bool:
    return typing.get_origin(tp) in (typing.Union, types.UnionType) and type(None) in typing.get_args(tp)


def describe(err: ValidationError, cls: type, where: str) -> str:
    """Pydantic's errors of validating ``cls`` in the house's words, one per line."""
    lines: list[str] = []
    unknown: dict[tuple[Any, ...], list[str]] = defaultdict(list)
    for e in err.errors(include_url=False):
        loc = tuple(e["loc"])
        if e["type"] in ("unexpected_keyword_argument", "extra_forbidden"):
            unknown[loc[:-1]].append(str(loc[-1]))
            continue
        path = _path(loc)
        value = e.get("input")
        if e["type"] == "value_error":
            msg = str(e["ctx"]["error"]) if "ctx" in e else e["msg"]
            lines.append(msg if not path or msg.startswith(path) else f"{path}: {msg}")
        elif e["type"] in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
            lo, hi, lo_open, hi_open = bounds(cls, loc)
            if loc and isinstance(loc[-1], int) and Ellipsis in typing.get_args(_field_type(cls, loc[:-1])):
                path = _path(loc[:-1])  # an element of a list: the list's name, as the messages always said
            lines.append(f"{path} = {_num(value)} is outside the allowed range {_interval(lo, hi, lo_open, hi_open)}")
        elif e["type"] == "missing":
            lines.append(f"{path}: missing (a value is required here)")
        elif e["type"] == "finite_number":
            lines.append(f"{path} = {value!r}: must be a finite number")
        else:
            lines.append(f"{path} = {value!r}: {e['msg'][0].lower()}{e['msg'][1:]}")
    for parent, keys in unknown.items():
        owner = _field_type(cls, parent)
        allowed = sorted(getattr(owner, "__pydantic_fields__", {}))
        head = _path(parent) or where
        lines.append(f"{head}: unknown key(s) {sorted(keys)}; allowed keys are {allowed}")
    return "; ".join(lines) if len(lines) < 2 else f"{where}: " + "; ".join(lines)


def _num(value: Any) -> str:
    try:
        return f"{float(value):g}"
    except (TypeError, ValueError):
        return repr(value)


def _path(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _strip(tp: Any) -> Any:
    """The class inside ``X | None``, ``tuple[X, ...]`` or ``Annotated[X, ...]``."""
    while True:
        origin = typing.get_origin(tp)
        if origin is typing.Annotated:
            tp = typing.get_args(tp)[0]
        elif origin in (typing.Union, types.UnionType):
            tp = next(a for a in typing.get_args(tp) if a is not type(None))
        else:
            return tp


def _field(cls: Any, loc: tuple[Any, ...]) -> tuple[Any, list[Any]]:
    """The type at ``loc`` inside configuration class ``cls`` and the constraints declared on it."""
    tp: Any = cls
    meta: list[Any] = []
    for part in loc:
        tp = _strip(tp)
        if isinstance(part, int):
            args = [a for a in typing.get_args(tp) if a is not Ellipsis]
            tp = args[min(part, len(args) - 1)] if args else Any
            meta = [m for m in meta if isinstance(m, Ends)]
            if typing.get_origin(tp) is typing.Annotated:
                for m in typing.get_args(tp)[1:]:
                    meta += m.metadata if isinstance(m, FieldInfo) else [m]
        else:
            fields = getattr(tp, "__pydantic_fields__", None)
            if not fields or part not in fields:
                return None, []
            tp, meta = fields[part].annotation, list(fields[part].metadata)
            if not meta:  # ``Annotated[float, Range(...)] | None``: the bounds sit inside the union
                meta = [m for a in typing.get_args(tp) if typing.get_origin(a) is typing.Annotated
                        for x in typing.get_args(a)[1:] for m in (x.metadata if isinstance(x, FieldInfo) else [x])]
    return tp, meta


def _field_type(cls: Any, loc: tuple[Any, ...]) -> Any:
    return _strip(_field(cls, loc)[0])


def bounds(cls: type, loc: tuple[Any, ...]) -> tuple[float, float, bool, bool]:
    """(lo, hi, lo_open, hi_open) declared for the field (or element) at ``loc`` (±inf where none is)."""
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    for m in _field(cls, loc)[1]:
        if isinstance(m, Ends):
            lo, hi = m.lo, m.hi
        elif isinstance(m, at.Gt):
            lo, lo_open = float(m.gt), True  # type: ignore[arg-type]
        elif isinstance(m, at.Ge):
            lo = float(m.ge)  # type: ignore[arg-type]
        elif isinstance(m, at.Lt):
            hi, hi_open = float(m.lt), True  # type: ignore[arg-type]
        elif isinstance(m, at.Le):
            hi = float(m.le)  # type: ignore[arg-type]
    return lo, hi, lo_open, hi_open


def read_mapping(path: str | Path, what: str) -> dict[str, Any]:
    """The YAML mapping in ``path`` (``what`` names it in the errors: ``"hydro config"``)."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{what} not found: {p}")
    data = yaml.safe_load(p.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"{p}: expected a mapping at the top level, got {type(data).__name__}")
    return data


def deep_merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` with ``over``'s keys, nested mappings merged key by key (how a file extends its ``base:``)."""
    out = dict(base)
    for k, v in over.items():
        out[k] = deep_merge(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) else v
    return out


def schema(cls: type) -> dict[str, Any]:
    """The JSON Schema of configuration class ``cls`` (what ``configs/schema/`` holds)."""
    return TypeAdapter(cls).json_schema()
