"""Data flows one way: each layer imports only the layers below it, and every module has a layer
(docs/design.md, "Layout", describes the layout once; the import-linter contracts in pyproject.toml
state the layers and the acyclic siblings, this test the finer per-layer table).

The library (errors, model, dsl, io, analysis) never imports the grasp application or the front end;
the application (``petrigrasp.grasp``) is the only user of the simulator; the report layer formats
results of both; the command line sits on top. ``petrigrasp`` itself (its ``__init__``, with
``petrigrasp.api``) is the flat API over the library.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

BASE = {"petrigrasp.errors", "petrigrasp.cachedir", "petrigrasp.sources", "petrigrasp.limits"}  # every layer
LIBRARY = BASE | {"petrigrasp.model", "petrigrasp.dsl", "petrigrasp.io", "petrigrasp.analysis"}
# package -> the first-party packages it may import (besides itself)
ALLOWED: dict[str, set[str]] = {
    "petrigrasp.errors": set(),
    "petrigrasp.cachedir": set(),
    "petrigrasp.limits": set(),
    "petrigrasp.sources": {"petrigrasp.errors", "petrigrasp.limits"},
    "petrigrasp.model": {"petrigrasp.errors", "petrigrasp.limits"},
    "petrigrasp.dsl": BASE | {"petrigrasp.model"},
    "petrigrasp.io": BASE | {"petrigrasp.model", "petrigrasp.dsl"},
    "petrigrasp.analysis": BASE | {"petrigrasp.model"},
    "petrigrasp.grasp": LIBRARY | {"simulator"},
    "petrigrasp.report": LIBRARY | {"petrigrasp.grasp"},
    "petrigrasp.cli": LIBRARY | {"petrigrasp", "petrigrasp.grasp", "petrigrasp.report"},
    "petrigrasp.__main__": {"petrigrasp.cli"},
    "petrigrasp": LIBRARY | {"petrigrasp.api"},  # the package's __init__ only: the flat API
    "petrigrasp.api": LIBRARY | {"petrigrasp.report"},
    "simulator": set(),
}
EXACT = {"petrigrasp"}  # the package itself is its __init__ module only, not everything below it


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _layer(module: str) -> str | None:
    for layer in sorted(ALLOWED, key=len, reverse=True):
        if module == layer or (layer not in EXACT and module.startswith(layer + ".")):
            return layer
    return None


def _imports(path: Path, module: str | None = None) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names: set[str] = set()
    package = (module or "").split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    for node in ast.walk(tree):  # lazy imports inside functions count too
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module)
        elif isinstance(node, ast.ImportFrom):  # relative: resolve against this module's package
            base = package[: len(package) - node.level + 1]
            names.add(".".join([*base, node.module] if node.module else base))
    return {n for n in names if n.split(".")[0] in ("petrigrasp", "simulator")}


def _sources() -> list[Path]:
    return sorted([*ROOT.joinpath("petrigrasp").rglob("*.py"), *ROOT.joinpath("simulator").rglob("*.py")])


def test_every_module_has_a_layer() -> None:
    assert [m for m in map(_module_name, _sources()) if _layer(m) is None] == []


def test_every_layer_imports_only_what_it_may() -> None:
    violations = []
    for path in _sources():
        module = _module_name(path)
        layer = _layer(module)
        assert layer is not None, module
        for imported in _imports(path, module):
            target = _layer(imported) or imported
            if target == layer:
                continue
            if target not in ALLOWED[layer]:
                violations.append(f"{module} ({layer}) imports {imported}")
    assert not violations, "\n".join(violations)


def test_the_check_finds_a_violation(tmp_path: Path) -> None:
    # the scanner itself must see imports, also the lazy ones inside functions
    f = tmp_path / "x.py"
    f.write_text("def f():\n    from petrigrasp.analysis import statespace\nimport simulator.gripper\n")
    assert _imports(f) == {"petrigrasp.analysis", "simulator.gripper"}
    rel = tmp_path / "net.py"  # as if it were petrigrasp/model/net.py
    rel.write_text("from ..analysis import check\nfrom . import expr\n")
    assert _imports(rel, "petrigrasp.model.net") == {"petrigrasp.analysis", "petrigrasp.model"}


def _private_imports(text: str) -> list[tuple[int, str]]:
    """(line, name) of every first-party import of an underscore name in ``text``, nested ones too."""
    found = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom) and (
            node.level or (node.module or "").split(".")[0] in ("petrigrasp", "simulator")
        ):
            found += [
                (node.lineno, a.name)
                for a in node.names
                if a.name.startswith("_") and not a.name.startswith("__")
            ]
    return found


def test_no_module_imports_another_modules_private_names() -> None:
    """A name that starts with an underscore is its module's own (httpx's rule): another module that
    needs it needs it public."""
    found = [
        f"{p.relative_to(ROOT)}:{line}: {name}"
        for p in _sources()
        for line, name in _private_imports(p.read_text(encoding="utf-8"))
    ]
    assert found == []


def test_the_private_import_scan_sees_function_local_and_relative_imports() -> None:
    text = (
        "from petrigrasp.errors import InputError\nimport numpy as np\nfrom numpy import _core\n"
        "def f():\n    from petrigrasp.analysis.properties import _hidden, tarjan\n"
        "    from .sampled import _template\n"
    )
    assert _private_imports(text) == [(5, "_hidden"), (6, "_template")]


def test_no_two_public_classes_share_a_name() -> None:
    """One name per concept (a Witness, a Sample, a Plant): two public classes of the same name across the
    package and the simulator make a reader guess which one a line means."""
    seen: dict[str, list[str]] = {}
    for path in _sources():
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                seen.setdefault(node.name, []).append(str(path.relative_to(ROOT)))
    assert {name: where for name, where in seen.items() if len(where) > 1} == {}
