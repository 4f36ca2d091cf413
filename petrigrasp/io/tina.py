"""Tina ``.net`` text format: import and export of P/T nets with read and inhibitor arcs and priorities.

The format, as Tina's ``ndrio`` reads it::

    net NAME
    pl P (M) [TIN -> TOUT]          # marking M (suffix K = 1000, M = 10^6); optional arcs by place
    tr T [: LABEL] [I] IN -> OUT    # IN: p, p*w (normal), p?w (read), p?-w (inhibitor); OUT: p, p*w
    pr T1 T2 > T3                   # T1 and T2 have priority over T3 ('<' the other way round)
    lb X LABEL / nt ...             # labels and notes: ignored

Names outside ``[A-Za-z0-9_']+`` (and the keywords) are written in braces, with ``{``, ``}`` and ``\\``
escaped by a backslash. Tina has no reset arcs, capacities, guards or signals: exporting a net with any of
them raises :class:`InterchangeError` unless ``allow_lossy=True`` (``--allow-lossy``), which drops
them. Time intervals other than ``[0,w[`` and stopwatch arcs have no counterpart in the model and are
rejected on import.

Priorities: Tina's are a relation between transitions, the model's integer levels (higher wins over every
lower one). Export writes the full relation between levels; import accepts a relation that is such a
layering (every transition ordered against every other one of another level) and numbers the levels
0, 1, 2, ...; only the order is meaningful, so levels 0 and 5 come back as 0 and 1.
"""

from __future__ import annotations

import re
from pathlib import Path

from petrigrasp.errors import InterchangeError, ModelError, Span
from petrigrasp.limits import integer
from petrigrasp.model.net import Net, Place

KEYWORDS = frozenset({"net", "pl", "tr", "pr", "lb", "nt"})
_ANAME = re.compile(r"[A-Za-z0-9_']+")
_NUMBER = re.compile(r"(\d+)([KM]?)")
_PUNCT = ("->", "?-", "!-", "*", "?", "!", "(", ")", ":", ">", "<", "[", "]", ",")


# -- export -----------------------------------------------------------------------------------------
def quote(name: str) -> str:
    """A Tina name: bare when it is alphanumeric and not a keyword, else in braces with escapes."""
    if _ANAME.fullmatch(name) and name not in KEYWORDS:
        return name
    return "{" + re.sub(r"([{}\\])", r"\\\1", name) + "}"


def lossy_features(net: Net) -> list[str]:
    """What of ``net`` the Tina format cannot carry; empty when export is exact."""
    from petrigrasp.io.pnml import few, interpreted_features

    lost = interpreted_features(net)
    resets = [t.name for t in net.transitions if t.resets]
    if resets:
        lost.append(f"reset arcs (on {few(resets)})")
    caps = [p.name for p in net.places if p.capacity is not None]
    if caps:
        lost.append(f"place capacities (on {few(caps)})")
    return lost


def to_tina(net: Net, *, allow_lossy: bool = False) -> str:
    """The net in Tina's ``.net`` format."""
    from petrigrasp.io.pnml import lossy_message

    lost = lossy_features(net)
    if lost and not allow_lossy:
        raise InterchangeError(lossy_message(net, "in Tina's .net format without loss", lost))
    for name in [net.name, *(p.name for p in net.places), *(t.name for t in net.transitions)]:
        if "\n" in name or "\r" in name:
            raise InterchangeError(f"name {name!r} holds a line break, which Tina's format cannot carry")
    out = [f"net {quote(net.name or 'net')}"]
    for p in net.places:
        out.append(f"pl {quote(p.name)}" + (f" ({p.initial})" if p.initial else ""))
    names = [quote(p.name) for p in net.places]
    for t in net.transitions:
        ins = [names[p] + (f"*{w}" if w != 1 else "") for p, w in t.inputs]
        ins += [f"{names[p]}?{w}" for p, w in t.reads]
        ins += [f"{names[p]}?-{w}" for p, w in t.inhibitors]
        outs = [names[p] + (f"*{w}" if w != 1 else "") for p, w in t.outputs]
        out.append(" ".join(["tr", quote(t.name), *ins, "->", *outs]))
    levels = sorted({t.priority for t in net.transitions})
    if len(levels) > 1:
        # One line per level above the lowest: it wins over every transition of every lower level.
        by_level = {lv: [quote(t.name) for t in net.transitions if t.priority == lv] for lv in levels}
        for i, lv in enumerate(levels[1:], start=1):
            lower = [n for below in levels[:i] for n in by_level[below]]
            out.append(" ".join(["pr", *by_level[lv], ">", *lower]))
    out.append("")
    return "\n".join(out)


def write_tina(net: Net, path: str | Path, *, allow_lossy: bool = False) -> None:
    """Write ``net`` in Tina's ``.net`` format to ``path``."""
    from petrigrasp.io.output import write_rendered

    write_rendered(path, lambda: to_tina(net, allow_lossy=allow_lossy))


# -- import -----------------------------------------------------------------------------------------
class _Token:
    __slots__ = ("col", "kind", "line", "value")

    def __init__(self, kind: str, value: str, line: int, col: int) -> None:
        self.kind, self.value, self.line, self.col = kind, value, line, col

    def __repr__(self) -> str:
        return f"{self.kind}:{self.value!r}@{self.line}:{self.col}"


class _Scanner:
    """A lazy tokenizer: notes and labels hold free text, so lines are skipped on demand."""

    def __init__(self, text: str, filename: str | None) -> None:
        self.text, self.filename = text, filename
        self.pos, self.line, self.line_start = 0, 1, 0
        self._peeked: _Token | None = None

    def span(self, line: int, col: int) -> Span:
        return Span(self.filename, line, col)

    def error(self, message: str, tok: _Token | None = None) -> InterchangeError:
        span = self.span(tok.line, tok.col) if tok else self.span(self.line, self.pos - self.line_start + 1)
        return InterchangeError(message, span, source=self.text)

    def _skip_blank(self) -> None:
        text, n = self.text, len(self.text)
        while self.pos < n:
            c = text[self.pos]
            if c == "\n":
                self.pos += 1
                self.line += 1
                self.line_start = self.pos
            elif c in " \t\r\f\v":
                self.pos += 1
            elif c == "#":
                end = text.find("\n", self.pos)
                self.pos = n if end < 0 else end
            else:
                return

    def skip_line(self, tok: _Token) -> None:
        """Drop the rest of ``tok``'s line (a note or label statement)."""
        self._peeked = None
        if self.line == tok.line:
            end = self.text.find("\n", self.pos)
            self.pos = len(self.text) if end < 0 else end

    def peek(self) -> _Token:
        if self._peeked is None:
            self._peeked = self._next()
        return self._peeked

    def take(self) -> _Token:
        tok = self.peek()
        self._peeked = None
        return tok

    def _next(self) -> _Token:
        self._skip_blank()
        text, start = self.text, self.pos
        line, col = self.line, start - self.line_start + 1
        if start >= len(text):
            return _Token("eof", "", line, col)
        c = text[start]
        if c == "{":
            value = []
            i = start + 1
            while i < len(text) and text[i] != "}":
                if text[i] == "\\" and i + 1 < len(text):
                    i += 1
                if text[i] == "\n":
                    raise InterchangeError("unterminated {...} name", self.span(line, col), source=text)
                value.append(text[i])
                i += 1
            if i >= len(text):
                raise InterchangeError("unterminated {...} name", self.span(line, col), source=text)
            self.pos = i + 1
            return _Token("name", "".join(value), line, col)
        m = _ANAME.match(text, start)
        if m:
            self.pos = m.end()
            word = m.group()
            return _Token("keyword" if word in KEYWORDS else "name", word, line, col)
        for p in _PUNCT:
            if text.startswith(p, start):
                self.pos = start + len(p)
                return _Token(p, p, line, col)
        raise InterchangeError(f"unexpected character {c!r}", self.span(line, col), source=text)

    def expect_name(self, what: str) -> _Token:
        tok = self.take()
        if tok.kind != "name":
            raise self.error(f"expected {what}, found {_show(tok)}", tok)
        return tok

    def number(self, what: str) -> int:
        tok = self.take()
        m = _NUMBER.fullmatch(tok.value) if tok.kind == "name" else None
        if m is None:
            raise self.error(f"expected {what} (an integer, optionally with K or M), found {_show(tok)}", tok)
        try:  # 3K is 3000: the cap holds for the value, its digits tested before converting
            zeros = {"": "", "K": "000", "M": "000000"}[m.group(2)]
            return integer(m.group(1) + zeros, what.split(" ", 1)[1])
        except ValueError as exc:
            raise self.error(str(exc), tok) from None


def _show(tok: _Token) -> str:
    return "end of file" if tok.kind == "eof" else repr(tok.value)


class _Builder:
    def __init__(self, scanner: _Scanner) -> None:
        self.s = scanner
        self.name = ""
        self.places: dict[str, int] = {}  # name -> marking, in order of first appearance
        self.declared_places: set[str] = set()
        self.transitions: dict[str, dict[str, list[tuple[str, int]]]] = {}
        self.declared_transitions: set[str] = set()
        self.priorities: list[tuple[str, str, _Token]] = []

    def place(self, name: str) -> None:
        self.places.setdefault(name, 0)

    def transition(self, name: str) -> dict[str, list[tuple[str, int]]]:
        if name not in self.transitions:
            self.transitions[name] = {"inputs": [], "outputs": [], "reads": [], "inhibitors": []}
        return self.transitions[name]


_ARC_KIND = {"*": "inputs", "?": "reads", "?-": "inhibitors"}


def _arc(s: _Scanner, *, output: bool) -> tuple[str, str, int]:
    """``name``, ``name*w``, ``name?w``, ``name?-w``: (name, kind key, weight)."""
    tok = s.expect_name("a name")
    nxt = s.peek()
    if nxt.kind in ("!", "!-"):
        raise s.error("stopwatch arcs are not supported (the model is untimed)", nxt)
    if nxt.kind not in _ARC_KIND:
        return tok.value, "inputs", 1
    s.take()
    if output and nxt.kind != "*":
        raise s.error(
            f"a {'read' if nxt.kind == '?' else 'inhibitor'} arc must go from a place to a transition", nxt
        )
    w_tok = s.peek()
    w = s.number("an arc weight")
    if w <= 0:
        raise s.error(f"arc weight must be positive, got {w}", w_tok)
    return tok.value, _ARC_KIND[nxt.kind], w


def _arc_list(s: _Scanner, *, output: bool) -> list[tuple[str, str, int, _Token]]:
    arcs = []
    while s.peek().kind == "name":
        at = s.peek()
        arcs.append((*_arc(s, output=output), at))
    return arcs


def _label_and_interval(s: _Scanner) -> None:
    if s.peek().kind == ":":
        s.take()
        s.expect_name("a label")
    if s.peek().kind in ("[", "]"):
        start = s.take()
        lo = s.number("an interval bound")
        if s.take().kind != ",":
            raise s.error("expected ',' in a time interval", start)
        hi = s.take()
        close = s.take()
        if not (start.kind == "[" and lo == 0 and hi.value == "w" and close.kind == "["):
            raise s.error("time intervals other than [0,w[ are not supported (the model is untimed)", start)


def _statement(b: _Builder, kw: _Token) -> None:
    s = b.s
    if kw.value in ("lb", "nt"):
        s.skip_line(kw)
    elif kw.value == "net":
        b.name = s.expect_name("a net name").value
    elif kw.value == "pl":
        tok = s.expect_name("a place name")
        if tok.value in b.declared_places:
            raise s.error(f"place '{tok.value}' is declared twice", tok)
        b.declared_places.add(tok.value)
        b.place(tok.value)
        if s.peek().kind == ":":
            s.take()
            s.expect_name("a label")
        if s.peek().kind == "(":
            s.take()
            b.places[tok.value] = s.number("a marking")
            close = s.take()
            if close.kind != ")":
                raise s.error(f"expected ')' after the marking, found {_show(close)}", close)
        if s.peek().kind == "name":
            ins = _arc_list(s, output=True)  # transitions that put tokens in the place
            arrow = s.take()
            if arrow.kind != "->":
                raise s.error(
                    f"expected '->' in the arcs of place '{tok.value}', found {_show(arrow)}", arrow
                )
            outs: list[tuple[str, str, int, _Token]] = _arc_list(s, output=False)
            for t, _, w, _at in ins:
                b.transition(t)["outputs"].append((tok.value, w))
            for t, key, w, _at in outs:
                b.transition(t)[key].append((tok.value, w))
        elif s.peek().kind == "->":
            s.take()
            for t, key, w, _at in _arc_list(s, output=False):
                b.transition(t)[key].append((tok.value, w))
    elif kw.value == "tr":
        tok = s.expect_name("a transition name")
        if tok.value in b.declared_transitions:
            raise s.error(f"transition '{tok.value}' is declared twice", tok)
        b.declared_transitions.add(tok.value)
        spec = b.transition(tok.value)
        _label_and_interval(s)
        ins = _arc_list(s, output=False)
        outs = []
        if s.peek().kind == "->":
            s.take()
            outs = _arc_list(s, output=True)
        elif ins:
            raise s.error(f"expected '->' in transition '{tok.value}', found {_show(s.peek())}", s.peek())
        for p, key, w, _at in ins:
            b.place(p)
            spec[key].append((p, w))
        for p, _, w, _at in outs:
            b.place(p)
            spec["outputs"].append((p, w))
    elif kw.value == "pr":
        left = [s.expect_name("a transition name")]
        while s.peek().kind == "name":
            left.append(s.take())
        op = s.take()
        if op.kind not in (">", "<"):
            raise s.error(f"expected '>' or '<' in a priority, found {_show(op)}", op)
        right = [s.expect_name("a transition name")]
        while s.peek().kind == "name":
            right.append(s.take())
        hi, lo = (left, right) if op.kind == ">" else (right, left)
        for h in hi:
            for lo_tok in lo:
                b.transition(h.value)
                b.transition(lo_tok.value)
                b.priorities.append((h.value, lo_tok.value, h))


def _levels(b: _Builder) -> dict[str, int]:
    """Integer levels equivalent to the priority relation, or an error when there are none."""
    if not b.priorities:
        return {}
    above: dict[str, set[str]] = {}
    for hi, lo, _ in b.priorities:
        above.setdefault(hi, set()).add(lo)
    names = list(b.transitions)
    # Transitive closure by a search from each transition; the relation is small (pr lines are few).
    below: dict[str, set[str]] = {}
    for t in names:
        seen: set[str] = set()
        todo = list(above.get(t, ()))
        while todo:
            u = todo.pop()
            if u not in seen:
                seen.add(u)
                todo.extend(above.get(u, ()))
        below[t] = seen
    first_tok = {hi: tok for hi, _, tok in reversed(b.priorities)}
    for t in names:
        if t in below[t]:
            raise b.s.error(f"priority cycle through transition '{t}'", first_tok.get(t))
    # In a layering t beats u exactly when t's set of beaten transitions strictly contains u's.
    level = {t: len(below[t]) for t in names}
    ranks = {v: i for i, v in enumerate(sorted(set(level.values())))}
    for t in names:
        for u in names:
            if (u in below[t]) != (level[t] > level[u]):
                relation = "has priority" if u in below[t] else "has no priority"
                raise b.s.error(
                    f"priorities are not expressible as levels: '{t}' {relation} over '{u}', which breaks "
                    "the layering petrigrasp needs (a transition of a higher level has priority over every "
                    "transition of every lower level)",
                    first_tok.get(t) or first_tok.get(u),
                )
    return {t: ranks[level[t]] for t in names}


def parse_tina(text: str, filename: str | None = None) -> Net:
    """Parse a net in Tina's ``.net`` format; ``filename`` is only for messages."""
    s = _Scanner(text, filename)
    b = _Builder(s)
    while True:
        tok = s.take()
        if tok.kind == "eof":
            break
        if tok.kind != "keyword":
            raise s.error(f"expected one of net, pl, tr, pr, lb, nt, found {_show(tok)}", tok)
        _statement(b, tok)
    name = b.name or (Path(filename).stem if filename and filename != "<stdin>" else "net")
    levels = _levels(b)
    if not b.places:  # as the net language and PNML say of a net without places
        raise InterchangeError(f"net '{name}' declares no places", s.span(1, 1), source=text)
    try:
        return Net.build(
            name,
            [Place(p, m) for p, m in b.places.items()],
            [
                {
                    "name": t,
                    "inputs": arcs["inputs"],
                    "outputs": arcs["outputs"],
                    "reads": arcs["reads"],
                    "inhibitors": arcs["inhibitors"],
                    "priority": levels.get(t, 0),
                }
                for t, arcs in b.transitions.items()
            ],
            source=text,
        )
    except ModelError as exc:
        raise InterchangeError(exc.message, Span(filename, 1, 1), source=text) from None


def read_tina(path: str | Path) -> Net:
    """Read a net from a Tina ``.net`` file (``-``: standard input)."""
    from petrigrasp.io.formats import source_name
    from petrigrasp.sources import read_text

    return parse_tina(read_text(path), source_name(path))
