"""Reading a parameter file: YAML (with YAML 1.2 floats) or JSON, and mappings read key by key with their
key paths, so every error names the key (``fingers[1].joints[0].link_length_m``)."""

from __future__ import annotations

import difflib
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from simulator.errors import ParameterError

from .schema import BUNDLED

_MISSING = object()


class KeyReader:
    """A mapping being read; remembers its key path and which keys were used (unknown keys are errors)."""

    def __init__(self, data: Any, path: str) -> None:
        if not isinstance(data, Mapping):
            raise ParameterError(f"{path or '<root>'}: expected a mapping, got {shown(data)}")
        self.data = data
        self.path = path
        self.used: set[str] = set()

    def _p(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self.used.add(key)
        if key in self.data:
            return self.data[key]
        if default is _MISSING:
            raise ParameterError(f"{self._p(key)}: missing")
        return default

    def has(self, key: str) -> bool:
        return key in self.data

    def num(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        positive: bool = False,
        nonneg: bool = False,
        le: float | None = None,
        ge: float | None = None,
    ) -> float:
        v = self.raw(key, default)
        return check_number(v, self._p(key), positive=positive, nonneg=nonneg, le=le, ge=ge)

    def integer(self, key: str, default: Any = _MISSING, *, minimum: int = 0) -> int:
        v = self.raw(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise ParameterError(f"{self._p(key)}: expected an integer >= {minimum}, got {shown(v)}")
        return int(v)

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        v = self.raw(key, default)
        if not isinstance(v, bool):
            raise ParameterError(f"{self._p(key)}: expected true or false, got {shown(v)}")
        return v

    def choice(self, key: str, choices: tuple[str, ...], default: Any = _MISSING) -> str:
        v = self.raw(key, default)
        if v not in choices:
            raise ParameterError(f"{self._p(key)}: expected one of {', '.join(choices)}, got {shown(v)}")
        return str(v)

    def text(self, key: str, default: Any = _MISSING) -> str:
        v = self.raw(key, default)
        if not isinstance(v, str) or not v:
            raise ParameterError(f"{self._p(key)}: expected a non-empty string, got {shown(v)}")
        return v

    def vec2(self, key: str, default: Any = _MISSING) -> tuple[float, float]:
        v = self.raw(key, default)
        p = self._p(key)
        if not isinstance(v, list | tuple) or len(v) != 2:
            raise ParameterError(f"{p}: expected a list of two numbers, got {shown(v)}")
        return (check_number(v[0], f"{p}[0]"), check_number(v[1], f"{p}[1]"))

    def sub(self, key: str) -> KeyReader:
        return KeyReader(self.raw(key), self._p(key))

    def items(self, key: str) -> list[KeyReader]:
        v = self.raw(key)
        if not isinstance(v, list) or not v:
            raise ParameterError(f"{self._p(key)}: expected a non-empty list, got {shown(v)}")
        return [KeyReader(x, f"{self._p(key)}[{i}]") for i, x in enumerate(v)]

    def finish(self, extra_allowed: set[str] | None = None) -> None:
        allowed = self.used | (extra_allowed or set())
        for key in self.data:
            if key not in allowed:
                near = difflib.get_close_matches(str(key), sorted(allowed), n=1)
                hint = f" (did you mean {near[0]}?)" if near else ""
                raise ParameterError(f"{self._p(str(key))}: unknown key{hint}")


def shown(v: Any) -> str:
    s = repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def check_number(
    v: Any,
    path: str,
    *,
    positive: bool = False,
    nonneg: bool = False,
    le: float | None = None,
    ge: float | None = None,
) -> float:
    """A finite real number with optional sign/bound constraints, or a ParameterError naming ``path``."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        kind = "a positive number" if positive else "a number"
        raise ParameterError(f"{path}: expected {kind}, got {shown(v)}")
    x = float(v)
    if not math.isfinite(x):
        raise ParameterError(f"{path}: expected a finite number, got {x!r}")
    if positive and x <= 0:
        raise ParameterError(f"{path}: expected a positive number, got {shown(v)}")
    if nonneg and x < 0:
        raise ParameterError(f"{path}: expected a number >= 0, got {shown(v)}")
    if le is not None and x > le:
        raise ParameterError(f"{path}: expected a number <= {le}, got {shown(v)}")
    if ge is not None and x < ge:
        raise ParameterError(f"{path}: expected a number >= {ge}, got {shown(v)}")
    return x


def read_file(path: str | Path) -> dict[str, Any]:
    """Load a YAML or JSON parameter file into a dict (errors name the file)."""
    p, text = read_text(path)
    return parse_text(p, text)


def read_text(path: str | Path) -> tuple[Path, str]:
    p = Path(path)
    if not p.exists() and str(path) in BUNDLED:
        p = BUNDLED[str(path)]
    try:
        return p, p.read_text(encoding="utf-8")
    except OSError as e:
        raise ParameterError(f"{path}: cannot read parameter file ({e.strerror})") from None


def parse_text(p: Path, text: str) -> dict[str, Any]:
    try:
        data = json.loads(text) if p.suffix.lower() == ".json" else yaml_load(text)
    except Exception as e:  # the parser's own message carries line and column
        raise ParameterError(f"{p}: not valid {'JSON' if p.suffix == '.json' else 'YAML'}: {e}") from None
    if not isinstance(data, dict):
        raise ParameterError(f"{p}: expected a mapping at the top level, got {shown(data)}")
    return data


def yaml_load(text: str) -> Any:
    """yaml.safe_load, but with YAML 1.2 floats: PyYAML (YAML 1.1) reads ``6.0e5`` as a string."""
    import re

    import yaml  # pyyaml; only needed for YAML files

    class Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]  # libyaml's parser
        pass

    float_re = re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    )
    Loader.add_implicit_resolver("tag:yaml.org,2002:float", float_re, list("-+0123456789."))
    return yaml.load(text, Loader=Loader)
