"""The typed surface: ``py.typed`` is shipped (PEP 561), the central modules declare
``__all__``, and what other layers import from a module is in it. (mypy itself runs in
``scripts/test``, configured in pyproject's ``[tool.mypy]``.)"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "vbi_ros"
SOURCES = sorted(p for p in PKG.rglob("*.py") if "__pycache__" not in p.parts)


def _part(path: Path) -> str:
    rel = path.relative_to(PKG)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def _module_file(module: str) -> Path | None:
    base = PKG.joinpath(*module.split(".")[1:])
    for f in (base.with_suffix(".py"), base / "__init__.py"):
        if f.is_file():
            return f
    return None


def _all(path: Path) -> list[str] | None:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__"
                                                for t in node.targets):
            return list(ast.literal_eval(node.value))
    return None


def _cross_layer_imports() -> dict[str, set[str]]:
    """module -> names imported from it by modules of another part of the package."""
    used: dict[str, set[str]] = {}
    for path in SOURCES:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and not node.level and node.module and \
                    node.module.startswith("vbi_ros.") and node.module.split(".")[1] != _part(path):
                used.setdefault(node.module, set()).update(a.name for a in node.names)
    return used


def test_py_typed_is_shipped():
    assert (PKG / "py.typed").is_file()
    text = (ROOT / "pyproject.toml").read_text()
    data = re.search(r"^\[tool\.setuptools\.package-data\]\nvbi_ros = \[(.*)\]$", text, re.M)
    assert data and '"py.typed"' in data.group(1)


CROSS = _cross_layer_imports()


@pytest.mark.parametrize("module", sorted(CROSS))
def test_what_other_layers_import_is_in_all(module):
    path = _module_file(module)
    assert path is not None, module
    names = _all(path)
    assert names is not None, f"{module} is imported by other layers: give it an __all__"
    public = {n for n in CROSS[module] if not n.startswith("_")}   # _kernel: shared, private
    assert public <= set(names), \
        f"{module}: {sorted(public - set(names))} imported by other layers, not in __all__"


@pytest.mark.parametrize("path", [p for p in SOURCES if p.name == "__init__.py"],
                         ids=lambda p: str(p.relative_to(PKG)))
def test_every_package_declares_all_and_it_resolves(path):
    names = _all(path)
    assert names is not None, f"{path.relative_to(ROOT)}: no __all__"
    tree = ast.parse(path.read_text())
    defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    for node in tree.body:
        if isinstance(node, ast.Assign):
            defined |= {t.id for t in node.targets if isinstance(t, ast.Name)}
        elif isinstance(node, ast.ImportFrom):
            defined |= {a.asname or a.name for a in node.names}
    here = path.parent
    lazy = "__getattr__" in defined   # names loaded on first use (PEP 562)
    for name in names:
        assert name in defined or lazy or (here / f"{name}.py").is_file() or \
            (here / name / "__init__.py").is_file(), f"{path.relative_to(ROOT)}: {name}?"
    # a package's public submodules are all listed
    public = {p.stem for p in here.glob("*.py") if not p.stem.startswith("_")} | \
        {p.name for p in here.iterdir() if (p / "__init__.py").is_file() and
         not p.name.startswith("_")}
    if public - {"__init__"} and not defined - {"__all__"}:   # a package of submodules only
        assert public - {"__init__"} <= set(names), sorted(public - set(names) - {"__init__"})
