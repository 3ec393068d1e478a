"""The configs' JSON Schemas: committed, current, and in agreement with the loaders on every shipped file."""

from __future__ import annotations

import copy
from pathlib import Path

import jsonschema
import pytest
import yaml

from agents.schemas import KINDS, SCHEMA_DIR, config_schema, stale_schemas
from auh_gym.config import env_config_from_dict
from hydro.bem.config import HydroConfig
from hydro.calibration.case import case_from_dict
from hydro.sim.config import SimConfig

ROOT = Path(__file__).resolve().parents[2]
LOADERS = {"hydro": HydroConfig.from_dict, "sim": SimConfig.from_dict, "env": env_config_from_dict,
           "calibration": case_from_dict}
FILES = [(k, p) for k in KINDS for p in sorted((ROOT / "configs" / k).glob("*.yaml")) if p.name != "sensors.yaml"]


def test_the_committed_schemas_are_current():
    assert stale_schemas(ROOT / SCHEMA_DIR) == [], "run `auh schema` and commit configs/schema/"


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_each_schema_is_valid_json_schema(kind):
    jsonschema.Draft202012Validator.check_schema(config_schema(kind))


@pytest.mark.parametrize(("kind", "path"), FILES, ids=[f"{k}/{p.name}" for k, p in FILES])
def test_every_shipped_file_names_its_schema_and_passes_it(kind, path):
    text = path.read_text()
    assert text.splitlines()[0] == f"# yaml-language-server: $schema=../schema/{kind}.schema.json"
    data = yaml.safe_load(text) or {}
    errors = [e.message for e in jsonschema.Draft202012Validator(config_schema(kind)).iter_errors(data)]
    assert errors == []


def _first_number(d: dict) -> tuple[list[str], float] | None:
    for k, v in d.items():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return [k], v
        if isinstance(v, dict) and (r := _first_number(v)):
            return [k, *r[0]], r[1]
    return None


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_the_schema_and_the_loader_refuse_the_same_mistakes(kind):
    path = next(p for k, p in FILES if k == kind and "base" not in (yaml.safe_load(p.read_text()) or {}))
    data = yaml.safe_load(path.read_text())
    validator = jsonschema.Draft202012Validator(config_schema(kind))
    typo = {**data, "bogus_key": 1}
    assert list(validator.iter_errors(typo))
    with pytest.raises(ValueError, match="bogus_key"):
        LOADERS[kind](typo)
    # an out-of-range number: what the schema refuses (its bounds), the loader refuses too
    for value in (1e12, -1e12):
        bad = copy.deepcopy(data)
        keys, _ = _first_number(bad)
        node = bad
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
        schema_says = bool(list(validator.iter_errors(bad)))
        try:
            LOADERS[kind](bad)
            loader_says = False
        except ValueError:
            loader_says = True
        assert loader_says or not schema_says, (keys, value)
