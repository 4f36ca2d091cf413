"""YAML inputs within limits: nesting, alias expansion, cycles and long integers refused before a
document is built, with the file and line (grasp/yamlfile.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from petrigrasp.errors import InputError
from petrigrasp.grasp.yamlfile import read_yaml
from petrigrasp.limits import MAX_NESTING, MAX_YAML_NODES


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _bomb(levels: int) -> str:
    """The billion laughs: each level a list of ten aliases of the one above, 10**levels leaves."""
    lines = ['a0: &a0 "lol"']
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, levels + 1)]
    return "\n".join(lines) + "\n"


def test_small_anchors_and_aliases_load(tmp_path: Path) -> None:
    data = read_yaml(_write(tmp_path, "base: &b {x: 1}\nuse: *b\nthree: [*b, *b, *b]\n"), "scenario")
    assert data["use"] == {"x": 1}
    assert len(data["three"]) == 3
    assert data.lines == {"base": 1, "use": 2, "three": 3}


def test_an_alias_bomb_is_refused_at_the_line_that_passes_the_limit(tmp_path: Path) -> None:
    # 10**4 leaves is within MAX_YAML_NODES, 10**5 just passes it: level 5, line 6
    assert 10**4 < MAX_YAML_NODES <= 10**5 + 10**4
    read_yaml(_write(tmp_path, _bomb(4)), "scenario")
    with pytest.raises(InputError, match=r"s\.yaml:6:\d+: the document expands to more than"):
        read_yaml(_write(tmp_path, _bomb(9)), "scenario")


def test_nesting_beyond_the_limit_is_refused(tmp_path: Path) -> None:
    """Refused with its position by our limit, or (10,000 levels, beyond libyaml's own 1,000, which its
    scanner meets before the first event reaches our check) by libyaml."""
    read_yaml(_write(tmp_path, "x: " + "[" * (MAX_NESTING - 1) + "]" * (MAX_NESTING - 1) + "\n"), "s")
    block = "x:\n" + "".join(f"{' ' * i}- \n" for i in range(0, 2 * MAX_NESTING + 4, 2))  # a list in each
    with pytest.raises(InputError, match=r"s\.yaml:65:\d+: too deeply nested"):
        read_yaml(_write(tmp_path, block), "s")
    beyond = r"s\.yaml:1:\d+: (too deeply nested|not valid YAML: exceeded maximum nesting depth)"
    with pytest.raises(InputError, match=beyond):
        read_yaml(_write(tmp_path, "x: " + "[" * 10_000 + "]" * 10_000 + "\n"), "s")


def test_a_long_integer_is_refused_with_its_line(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"s\.yaml: line 2: an integer of 5000 digits"):
        read_yaml(_write(tmp_path, "a: 1\nb: " + "9" * 5000 + "\n"), "s")


def test_python_tags_are_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"s\.yaml:1:\d+: not valid YAML"):
        read_yaml(_write(tmp_path, "x: !!python/object/apply:os.system ['true']\n"), "s")


def test_an_alias_inside_its_own_anchor_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"s\.yaml:1:\d+: alias \*a refers to the collection that holds it"):
        read_yaml(_write(tmp_path, "x: &a [1, *a]\n"), "s")
