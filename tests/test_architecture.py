"""The house's rules, checked on the source: what a module may import and how long it may grow.

- ``auh_gym`` never imports ``agents``, and ``hydro`` neither (dependencies point one way: agents → auh_gym → hydro);
  ``hydro`` imports no RL library, and Capytaine only in ``hydro/bem.py``; loading a database and computing RAOs
  do not import Capytaine;
- no module takes another module's private name (``from x import _y``, or ``x._y`` on an imported module): what
  another module needs is public;
- no module is longer than 600 lines.

Import cycles and imports that run up a layer are checked once ``hydro`` is split into layered sub-packages.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("hydro", "auh_gym", "agents")
MAX_LINES = 600
ALLOWED_UPWARD = {"hydro": set(), "auh_gym": {"hydro"}, "agents": {"auh_gym", "hydro"}}


def _modules() -> list[tuple[str, Path]]:
    out = []
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            rel = p.relative_to(ROOT).with_suffix("")
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            out.append((".".join(parts), p))
    return out


MODULES = _modules()
NAMES = {name for name, _ in MODULES}


def _imports(tree: ast.AST) -> list[tuple[str, list[str], int]]:
    """(module, imported names, line) of every import, nested ones included."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, [], node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, [a.name for a in node.names], node.lineno))
    return out


@pytest.mark.parametrize("name, path", MODULES, ids=[n for n, _ in MODULES])
def test_dependencies_point_one_way(name, path):
    pkg = name.split(".")[0]
    tree = ast.parse(path.read_text())
    bad = [f"line {line}: {mod}" for mod, _, line in _imports(tree)
           if mod.split(".")[0] in PACKAGES and mod.split(".")[0] != pkg
           and mod.split(".")[0] not in ALLOWED_UPWARD[pkg]]
    assert not bad, f"{name} imports against the layering ({pkg} may use {sorted(ALLOWED_UPWARD[pkg])}): {bad}"


@pytest.mark.parametrize("name, path", MODULES, ids=[n for n, _ in MODULES])
def test_no_private_name_of_another_module(name, path):
    tree = ast.parse(path.read_text())
    bad = []
    aliases: dict[str, str] = {}  # local name → first-party module it is bound to
    for mod, names, line in _imports(tree):
        if mod.split(".")[0] not in PACKAGES:
            continue
        for n in names:
            full = f"{mod}.{n}"
            if full in NAMES:
                aliases[n] = full
            elif n.startswith("_") and not n.startswith("__") and mod != name:
                bad.append(f"line {line}: from {mod} import {n}")
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in NAMES:
                    aliases[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                and node.attr.startswith("_") and not node.attr.startswith("__") and aliases[node.value.id] != name):
            bad.append(f"line {node.lineno}: {node.value.id}.{node.attr}")
    assert not bad, f"{name} uses another module's private names: {bad}"


@pytest.mark.parametrize("name, path", MODULES, ids=[n for n, _ in MODULES])
def test_no_module_is_over_600_lines(name, path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{name} has {n} lines (at most {MAX_LINES}): split it along a seam"


def _top_imports(path: Path) -> set[str]:
    return set(re.findall(r"^\s*(?:from|import)\s+([a-zA-Z_][\w]*)", path.read_text(), flags=re.M))


def test_hydro_has_no_rl_imports_and_one_capytaine_importer():
    capy = []
    for f in sorted((ROOT / "hydro").rglob("*.py")):
        mods = _top_imports(f)
        assert not mods & {"gymnasium", "stable_baselines3", "torch", "auh_gym", "agents"}, f
        if "capytaine" in mods:
            capy.append(f.name)
    assert capy == ["bem.py"]


def test_loading_and_rao_do_not_import_capytaine():
    code = ("import sys, hydro.database, hydro.rao, hydro.report, hydro.cli; "
            "print(sorted(m for m in ('capytaine', 'gymnasium', 'torch') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"
