"""The house's rules, checked on the source: what a module may import, where, and how long it may grow.

- dependencies point one way: agents → auh_gym → hydro → auh_runner (``auh_gym`` never imports ``agents``);
  ``hydro`` imports no RL library, and Capytaine only in ``hydro/bem/solve.py``; loading a database and computing
  RAOs do not import Capytaine;
- inside ``hydro`` the sub-packages are layers, each importing only its own and lower ones: the foundations
  (``hydro/*.py``) → ``sea`` → ``bem`` → ``freq`` → ``sim`` → ``calibration`` → ``apps``;
- no import cycles between modules, at module level or inside functions;
- imports are at the top of modules, except in the command-line front doors (which import a command's machinery
  when it runs, so that ``auh --help`` answers at once) and of modules that pull in a heavy library (Capytaine,
  Matplotlib, PyTorch, Stable-Baselines3, Ray, MoviePy) on import;
- no module takes another module's private name (``from x import _y``, or ``x._y`` on an imported module): what
  another module needs is public;
- no module is longer than 600 lines.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("auh_runner", "hydro", "auh_gym", "agents")
MAX_LINES = 600
ALLOWED_UPWARD = {"auh_runner": set(), "hydro": {"auh_runner"}, "auh_gym": {"hydro", "auh_runner"},
                  "agents": {"auh_gym", "hydro", "auh_runner"}}
HYDRO_LAYERS = ("sea", "bem", "freq", "sim", "calibration", "apps")
"""hydro's sub-packages, lowest first (its top-level modules, the foundations, lie below them all)."""
ENTRY_POINTS = {"hydro.apps.cli", "hydro.calibration.cli", "agents.cli"}
HEAVY_LIBRARIES = {"capytaine", "matplotlib", "torch", "stable_baselines3", "sb3_contrib", "ray", "moviepy", "rl_zoo3"}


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
            capy.append(f.relative_to(ROOT).as_posix())
    assert capy == ["hydro/bem/solve.py"]


def test_loading_and_rao_do_not_import_capytaine():
    code = ("import sys, hydro.bem.database, hydro.freq.rao, hydro.freq.stations, hydro.apps.report, hydro.apps.cli; "
            "print(sorted(m for m in ('capytaine', 'gymnasium', 'torch') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"


def _edges() -> dict[str, list[tuple[str, bool, int]]]:
    """Per module: (first-party module imported, whether inside a function or class, line)."""
    out: dict[str, list[tuple[str, bool, int]]] = {}
    for name, path in MODULES:
        edges: list[tuple[str, bool, int]] = []

        def walk(node: ast.AST, nested: bool, edges=edges, name=name) -> None:
            for ch in ast.iter_child_nodes(node):
                if isinstance(ch, ast.Import):
                    edges += [(a.name, nested, ch.lineno) for a in ch.names]
                elif isinstance(ch, ast.ImportFrom) and ch.module and ch.level == 0:
                    edges += [(f"{ch.module}.{a.name}" if f"{ch.module}.{a.name}" in NAMES else ch.module, nested,
                               ch.lineno) for a in ch.names]
                walk(ch, nested or isinstance(ch, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)))

        walk(ast.parse(path.read_text()), False)
        out[name] = edges
    return out


EDGES = _edges()


def _heavy() -> set[str]:
    """First-party modules whose import pulls in a heavy library (through module-level imports)."""
    heavy: set[str] = set()
    changed = True
    while changed:
        changed = False
        for name, edges in EDGES.items():
            if name not in heavy and any(m.split(".")[0] in HEAVY_LIBRARIES or m in heavy
                                         for m, nested, _ in edges if not nested):
                heavy.add(name)
                changed = True
    return heavy


def _layer(name: str) -> int:
    parts = name.split(".")
    return HYDRO_LAYERS.index(parts[1]) + 1 if len(parts) > 2 or (len(parts) == 2 and parts[1] in HYDRO_LAYERS) \
        else 0


def test_no_import_cycles():
    graph = {n: sorted({m for m, _, _ in e if m in NAMES and m != n}) for n, e in EDGES.items()}
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(n: str, stack: list[str]) -> None:
        state[n] = 1
        for m in graph[n]:
            if state.get(m) == 1:
                cycles.append(stack[stack.index(m):] + [n, m] if m in stack else [n, m])
            elif m not in state:
                visit(m, stack + [n])
        state[n] = 2

    for n in graph:
        if n not in state:
            visit(n, [])
    assert not cycles, "import cycles: " + "; ".join(" → ".join(c) for c in cycles)


def test_the_layer_test_knows_hydro_layout():
    subpackages = {p.name for p in (ROOT / "hydro").iterdir() if (p / "__init__.py").exists()}
    assert subpackages == set(HYDRO_LAYERS), "a hydro sub-package outside HYDRO_LAYERS: give it its layer"
    assert _layer("hydro.constants") == 0 and _layer("hydro.sea.spectra") == 1 and _layer("hydro.apps.cli") == 6


@pytest.mark.parametrize("name", [n for n, _ in MODULES if n.startswith("hydro.")])
def test_no_import_runs_up_a_layer(name):
    bad = [f"line {line}: {m} ({HYDRO_LAYERS[_layer(m) - 1] if _layer(m) else 'foundations'})"
           for m, _, line in EDGES[name] if m.startswith("hydro.") and m in NAMES and _layer(m) > _layer(name)]
    assert not bad, f"{name} imports from a higher layer: {bad}"


@pytest.mark.parametrize("name", [n for n, _ in MODULES if n not in ENTRY_POINTS])
def test_imports_are_at_the_top(name):
    heavy = _heavy()
    bad = [f"line {line}: {m}" for m, nested, line in EDGES[name]
           if nested and m.split(".")[0] in PACKAGES and m not in heavy]
    assert not bad, f"{name} imports inside functions what it could import at the top: {bad}"


def test_the_heavy_module_rule_sees_capytaine_and_matplotlib():
    heavy = _heavy()
    assert "hydro.bem.solve" in heavy and "hydro.bem.database" not in heavy and "hydro.freq.rao" not in heavy
