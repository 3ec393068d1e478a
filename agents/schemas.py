"""JSON Schemas of the YAML configurations, one per kind, for editors to check a user's file as it is typed.

``auh schema`` writes ``configs/schema/<kind>.schema.json`` for the kinds below; every shipped YAML file names
its schema in its first line (``# yaml-language-server: $schema=../schema/<kind>.schema.json``), which the YAML
language server (VS Code's YAML extension, and any editor that runs it) reads. The schemas come from the same
declarations that validate the files (:mod:`hydro.validation`), so they cannot drift apart from them;
``auh schema --check`` (and the tests) fail when the committed ones are stale.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from auh_gym.config import EnvConfig, sensor_presets
from hydro.atomic import atomic_text
from hydro.bem.config import HydroConfig
from hydro.calibration.case import CaseConfig
from hydro.sim.config import SimConfig
from hydro.validation import schema

SCHEMA_DIR = Path("configs/schema")
"""Where the schemas are kept, relative to the project root."""
KINDS = {"hydro": HydroConfig, "sim": SimConfig, "env": EnvConfig, "calibration": CaseConfig}
"""Config kind → the class its YAML files are read into (``configs/<kind>/*.yaml``)."""
DIALECT = "https://json-schema.org/draft/2020-12/schema"


def _finite(node: Any) -> Any:
    """The schema without defaults JSON cannot hold (infinite depths: YAML's ``.inf``, said in the description)."""
    if isinstance(node, dict):
        out = {}
        for k, v in node.items():
            if k == "default" and _has_inf(v):
                continue
            out[k] = _finite(v)
        return out
    if isinstance(node, list):
        return [_finite(v) for v in node]
    return node


def _has_inf(v: Any) -> bool:
    if isinstance(v, float):
        return not math.isfinite(v)
    if isinstance(v, list | tuple):
        return any(_has_inf(x) for x in v)
    if isinstance(v, dict):
        return any(_has_inf(x) for x in v.values())
    return False


def config_schema(kind: str) -> dict[str, Any]:
    """The JSON Schema of config kind ``kind`` (a key of :data:`KINDS`)."""
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r}; allowed: {sorted(KINDS)}")
    s = _finite(schema(KINDS[kind]))
    props = s["properties"]
    if kind in ("env", "calibration"):
        props["base"] = {"type": "string", "description": "A file of the same kind this one extends (deep-merged)."}
    if kind == "calibration":
        props.pop("source", None)  # set from the file read, never written
    if kind == "env":
        sensors = dict(s["$defs"]["SensorConfig"])
        sensors["properties"] = {"preset": {"enum": sorted(sensor_presets())}, **sensors["properties"]}
        s["$defs"]["SensorConfig"] = sensors
        props["sensors"] = {"anyOf": [{"enum": sorted(sensor_presets())}, {"$ref": "#/$defs/SensorConfig"}],
                            "description": "A sensor preset's name, or a preset (``preset``) with overrides."}
    return {"$schema": DIALECT, "$id": f"{kind}.schema.json", **s}


def schema_text(kind: str) -> str:
    """:func:`config_schema` as the file's text."""
    return json.dumps(config_schema(kind), indent=2, ensure_ascii=False) + "\n"


def write_schemas(out: Path = SCHEMA_DIR) -> list[Path]:
    """Write every kind's schema into ``out`` (atomically); return the files."""
    out.mkdir(parents=True, exist_ok=True)
    return [atomic_text(out / f"{kind}.schema.json", schema_text(kind)) for kind in KINDS]


def stale_schemas(out: Path = SCHEMA_DIR) -> list[str]:
    """Kinds whose schema in ``out`` is missing or differs from the declarations."""
    return [k for k in KINDS if not (out / f"{k}.schema.json").is_file()
            or (out / f"{k}.schema.json").read_text() != schema_text(k)]
