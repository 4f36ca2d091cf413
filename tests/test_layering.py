"""Data flows one way (DESIGN section 2): each layer imports only the layers below it."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# package -> the first-party packages it may import (besides itself)
ALLOWED: dict[str, set[str]] = {
    "petrigrasp.errors": set(),
    "petrigrasp.model": {"petrigrasp.errors"},
    "petrigrasp.dsl": {"petrigrasp.errors", "petrigrasp.model"},
    "petrigrasp.io": {"petrigrasp.errors", "petrigrasp.model", "petrigrasp.dsl"},
    "petrigrasp.analysis": {"petrigrasp.errors", "petrigrasp.model"},
    "petrigrasp.execution": {"petrigrasp.errors", "petrigrasp.model"},
    "simulator": set(),
}
# only these may import the simulator (the front end and the runner that joins plant and coordinator)
SIMULATOR_USERS = {"petrigrasp.cli", "petrigrasp.runner", "petrigrasp.main_job", "petrigrasp.scenario"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _layer(module: str) -> str | None:
    for layer in sorted(ALLOWED, key=len, reverse=True):
        if module == layer or module.startswith(layer + "."):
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
            base = package[:len(package) - node.level + 1]
            names.add(".".join([*base, node.module] if node.module else base))
    return {n for n in names if n.split(".")[0] in ("petrigrasp", "simulator")}


def _sources() -> list[Path]:
    return sorted([*ROOT.joinpath("petrigrasp").rglob("*.py"), *ROOT.joinpath("simulator").rglob("*.py")])


def test_every_layer_imports_only_what_it_may() -> None:
    violations = []
    for path in _sources():
        module = _module_name(path)
        layer = _layer(module)
        for imported in _imports(path, module):
            target = _layer(imported) or imported
            if imported.startswith("simulator") and not module.startswith("simulator"):
                if module not in SIMULATOR_USERS:
                    violations.append(f"{module} imports {imported}: only {sorted(SIMULATOR_USERS)} may")
                continue
            if layer is None or target == layer or imported.startswith(layer + "."):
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
