"""Dependency rules of the design: agents → auh_gym → hydro; Capytaine only in hydro/bem.py."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _imports(path: Path) -> set[str]:
    text = path.read_text()
    return set(re.findall(r"^\s*(?:from|import)\s+([a-zA-Z_][\w]*)", text, flags=re.M))


def test_hydro_has_no_rl_imports_and_one_capytaine_importer():
    capy = []
    for f in sorted((ROOT / "hydro").rglob("*.py")):
        mods = _imports(f)
        assert not mods & {"gymnasium", "stable_baselines3", "torch", "auh_gym", "agents"}, f
        if "capytaine" in mods:
            capy.append(f.name)
    assert capy == ["bem.py"]


def test_loading_and_rao_do_not_import_capytaine():
    code = ("import sys, hydro.database, hydro.rao, hydro.report, hydro.cli; "
            "print(sorted(m for m in ('capytaine', 'gymnasium', 'torch') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == "[]"
