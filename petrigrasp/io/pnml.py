"""PNML (ISO/IEC 15909-2, ``ptnet``) import and export.

Import reads every ``<page>`` (nested too), resolves ``referencePlace``/``referenceTransition`` chains to
their targets, and understands the usual non-standard extensions for inhibitor, reset and read arcs
(``<arc type="...">``, a ``<type value="..."/>`` child, pm4py's ``<arctype>``) and
``<capacity>``. Tags are matched by local name, so the 2009 grammar namespace or none at all both work.

Names: the model's place and transition names must be unique, PNML ``<name>`` labels need not be, so the
**id** becomes the model's name; :func:`read_pnml_names` returns the human names by id.

Export writes one page with ids equal to the model's names (a net name is kept through ``<name>``, which
is read with surrounding whitespace stripped). Guards, signals, environment rules, final
predicates and priorities have no PNML ptnet counterpart: writing a net that has any of them raises
:class:`InterchangeError` unless ``allow_lossy=True`` is given, in which case they are dropped.
"""

from __future__ import annotations

import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from typing import TYPE_CHECKING

from petrigrasp.errors import InterchangeError, ModelError, Span
from petrigrasp.model.net import Net, Place

if TYPE_CHECKING:  # pragma: no cover - pathlib costs 4 ms of start-up that reading never needs
    from pathlib import Path

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET_TYPE = "http://www.pnml.org/version-2009/grammar/ptnet"
TOOL = "petrigrasp"

HIGH_LEVEL_MESSAGE = "coloured (high-level) PNML is not supported; petrigrasp reads P/T nets (ptnet)"
_HL_TYPE_MARKERS = ("symmetricnet", "hlpn", "pt-hlpng", "highlevelnet", "hlcorestructure")
# Labels that only occur in high-level nets, by the element that carries them.
_HL_LABELS = {
    "place": {"type", "hlinitialMarking"},
    "arc": {"hlinscription"},
    "transition": {"condition"},
}
_ARC_TYPES = {"": "normal", "normal": "normal", "regular": "normal", "inhibitor": "inhibitor",
              "reset": "reset", "read": "read", "test": "read"}
_NODE_TAGS = {"place", "transition", "referencePlace", "referenceTransition"}
MAX_COUNT = 2**31 - 1
_INT = re.compile(r"\s*([+-]?\d+)\s*")  # int() alone would accept "1_000"
_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def _local(tag: object) -> str:
    return tag.rpartition("}")[2] if isinstance(tag, str) else ""


def _children(el: ET.Element, name: str) -> Iterator[ET.Element]:
    return (c for c in el if _local(c.tag) == name)


def _child(el: ET.Element, name: str) -> ET.Element | None:
    return next(_children(el, name), None)


class _Reader:
    """One PNML document being read; knows how to point at an element for an error."""

    def __init__(self, data: bytes | str, filename: str | None) -> None:
        self.data = data
        self.filename = filename
        self.source = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
        self._order: dict[ET.Element, int] | None = None
        self._starts: list[tuple[int, int]] | None = None
        try:
            self.root = ET.fromstring(data)
        except ET.ParseError as exc:
            line, col = exc.position
            text = re.sub(r": line \d+, column \d+$", "", str(exc))
            raise InterchangeError(f"malformed XML: {text}", Span(filename, line, col + 1),
                                   source=self.source) from None

    # -- positions ------------------------------------------------------------------------------
    # The C parser keeps no positions. Only when an error needs one, the text is scanned again with
    # expat, whose start-tag events come in the same document order as ``root.iter()``.
    def span(self, el: ET.Element | None) -> Span:
        if el is None:
            return Span(self.filename, 1, 1)
        if self._order is None:
            self._order = {e: i for i, e in enumerate(self.root.iter())}
            self._starts = self._scan_starts()
        assert self._starts is not None
        i = self._order.get(el)
        if i is None or i >= len(self._starts):
            return Span(self.filename, 1, 1)
        line, col = self._starts[i]
        return Span(self.filename, line, col)

    def _scan_starts(self) -> list[tuple[int, int]]:
        from xml.parsers import expat

        starts: list[tuple[int, int]] = []
        parser = expat.ParserCreate()

        def start(_name: str, _attrs: dict[str, str]) -> None:
            starts.append((parser.CurrentLineNumber, parser.CurrentColumnNumber + 1))

        parser.StartElementHandler = start
        parser.Parse(self.data, True)
        return starts

    def error(self, message: str, el: ET.Element | None) -> InterchangeError:
        return InterchangeError(message, self.span(el), source=self.source)

    # -- labels ---------------------------------------------------------------------------------
    def label_text(self, el: ET.Element, label: str) -> tuple[str, ET.Element] | None:
        """The ``<text>`` of a ``<label>`` child, with the element to point at."""
        lab = _child(el, label)
        if lab is None:
            return None
        text = _child(lab, "text")
        if text is None:
            return None
        return (text.text or ""), text

    def integer(self, el: ET.Element, label: str, what: str, owner: str) -> int | None:
        found = self.label_text(el, label)
        if found is None:
            return None
        raw, at = found
        m = _INT.fullmatch(raw)
        if m is None:
            raise self.error(f"{owner}: {what} {raw.strip()!r} is not an integer", at)
        value = int(m.group(1))
        if abs(value) > MAX_COUNT:  # the state space packs counts into machine integers
            raise self.error(f"{owner}: {what} {value} is too large (at most {MAX_COUNT})", at)
        return value

    def high_level(self, why: str, el: ET.Element | None) -> InterchangeError:
        return self.error(f"{HIGH_LEVEL_MESSAGE} ({why})", el)

    def check_labels(self, el: ET.Element, kind: str, ident: str) -> None:
        """Reject the labels and ``<structure>`` terms that only high-level nets have."""
        hl = _HL_LABELS.get(kind, set())
        for c in el:
            tag = _local(c.tag)
            if tag in ("toolspecific", "graphics"):
                continue
            if tag in hl:
                raise self.high_level(f"{kind} '{ident}' has a <{tag}> label", c)
            for d in c.iter():
                if _local(d.tag) == "structure":
                    raise self.high_level(f"{kind} '{ident}' has a <structure> term", d)


def _read(data: bytes | str, filename: str | None) -> tuple[Net, dict[str, str]]:
    r = _Reader(data, filename)
    root = r.root
    if _local(root.tag) == "net":
        nets = [root]  # tolerate a bare <net> document
    elif _local(root.tag) != "pnml":
        raise r.error(f"not a PNML document: the root element is <{_local(root.tag)}>, expected <pnml>", root)
    else:
        nets = list(_children(root, "net"))
    if not nets:
        raise r.error("no <net> element in the PNML document", root)
    if len(nets) > 1:
        ids = ", ".join(repr(n.get("id")) for n in nets)
        raise r.error(f"the PNML document holds {len(nets)} nets ({ids}); petrigrasp reads one net per file",
                      nets[1])
    net_el = nets[0]
    net_id = net_el.get("id") or ""
    net_type = net_el.get("type") or ""
    if any(marker in net_type.lower() for marker in _HL_TYPE_MARKERS):
        raise r.high_level(f"net '{net_id}' has type {net_type}", net_el)

    # Depth-first walk of the pages in document order: the model's place order is the file's.
    seen: dict[str, ET.Element] = {}
    kinds: dict[str, str] = {}
    places: list[ET.Element] = []
    transitions: list[ET.Element] = []
    refs: dict[str, ET.Element] = {}
    arcs: list[ET.Element] = []
    joints: tuple[str, ...] = ()

    def register(el: ET.Element, kind: str) -> str:
        ident = el.get("id")
        if ident is None:
            raise r.error(f"<{kind}> without an id", el)
        if ident in seen:
            first = r.span(seen[ident])
            raise r.error(f"duplicate id '{ident}' (first used by the <{kinds[ident]}> at line {first.line})",
                          el)
        seen[ident] = el
        kinds[ident] = kind
        return ident

    stack = [iter(net_el)]
    while stack:
        for child in stack[-1]:
            tag = _local(child.tag)
            if tag == "page":
                if child.get("id") is not None:
                    register(child, tag)
                stack.append(iter(child))
                break
            if tag == "place":
                register(child, tag)
                places.append(child)
            elif tag == "transition":
                register(child, tag)
                transitions.append(child)
            elif tag in ("referencePlace", "referenceTransition"):
                refs[register(child, tag)] = child
            elif tag == "arc":
                if child.get("id") is not None:
                    register(child, tag)
                arcs.append(child)
            elif tag in ("declaration", "declarations"):
                raise r.high_level(f"<{tag}> of sorts and variables", child)
            elif tag == "toolspecific" and child.get("tool") == TOOL and len(stack) == 1:
                joints = tuple((j.text or "").strip() for js in _children(child, "joints")
                               for j in _children(js, "joint"))
        else:
            stack.pop()

    names: dict[str, str] = {}

    def display_name(el: ET.Element, ident: str) -> str:
        found = r.label_text(el, "name")
        return found[0].strip() if found is not None and found[0].strip() else ident

    place_specs: list[tuple[str, int, int | None]] = []
    for el in places:
        pid = el.get("id", "")
        r.check_labels(el, "place", pid)
        names[pid] = display_name(el, pid)
        initial = r.integer(el, "initialMarking", "initial marking", f"place '{pid}'")
        if initial is not None and initial < 0:
            raise r.error(f"place '{pid}': negative initial marking {initial}",
                          r.label_text(el, "initialMarking")[1])  # type: ignore[index]
        capacity = r.integer(el, "capacity", "capacity", f"place '{pid}'")
        if capacity is not None and capacity < 0:
            raise r.error(f"place '{pid}': negative capacity {capacity}",
                          r.label_text(el, "capacity")[1])  # type: ignore[index]
        if capacity is not None and (initial or 0) > capacity:
            raise r.error(f"place '{pid}': initial marking {initial} exceeds its capacity {capacity}", el)
        place_specs.append((pid, initial or 0, capacity))

    for el in transitions:
        tid = el.get("id", "")
        r.check_labels(el, "transition", tid)
        names[tid] = display_name(el, tid)

    resolved: dict[str, str] = {}

    def resolve(ident: str) -> str:
        """Follow reference nodes to the place or transition they stand for."""
        chain: list[str] = []
        cur = ident
        while kinds.get(cur) in ("referencePlace", "referenceTransition") and cur not in resolved:
            if cur in chain:
                cycle = " -> ".join([*chain[chain.index(cur):], cur])
                raise r.error(f"reference cycle: {cycle}", refs[cur])
            chain.append(cur)
            target = refs[cur].get("ref")
            if target is None:
                raise r.error(f"<{kinds[cur]}> '{cur}' has no ref attribute", refs[cur])
            if target not in kinds:
                raise r.error(f"<{kinds[cur]}> '{cur}' refers to unknown node '{target}'", refs[cur])
            cur = target
        end = resolved.get(cur, cur)
        for link in chain:
            want = "place" if kinds[link] == "referencePlace" else "transition"
            if kinds[end] != want:
                raise r.error(f"<{kinds[link]}> '{link}' refers to '{end}', which is a {kinds[end]}, "
                              f"not a {want}", refs[link])
            resolved[link] = end
        return end

    for ident in refs:
        resolve(ident)

    place_names = {p[0] for p in place_specs}
    specs: dict[str, dict[str, list[tuple[str, int]]]] = {
        el.get("id", ""): {"inputs": [], "outputs": [], "reads": [], "inhibitors": [], "resets": []}
        for el in transitions
    }
    for el in arcs:
        aid = el.get("id")
        src, dst = el.get("source"), el.get("target")
        who = f"arc '{aid}'" if aid is not None else f"arc {src!r} -> {dst!r}"
        r.check_labels(el, "arc", aid or "")
        ends = []
        for role, ident in (("source", src), ("target", dst)):
            if ident is None:
                raise r.error(f"{who} has no {role} attribute", el)
            if ident not in kinds:
                raise r.error(f"{who}: {role} '{ident}' is not a node of the net", el)
            node = resolve(ident)
            if kinds[node] not in ("place", "transition"):
                raise r.error(f"{who}: {role} '{ident}' is a <{kinds[node]}>, not a place or transition", el)
            ends.append(node)
        s, t = ends
        if (s in place_names) == (t in place_names):
            both = "places" if s in place_names else "transitions"
            raise r.error(f"{who} connects two {both} ('{s}' -> '{t}'); arcs join a place and a transition",
                          el)
        kind = _arc_kind(r, el, who)
        weight = r.integer(el, "inscription", "inscription", who)
        if weight is not None and weight <= 0:
            raise r.error(f"{who}: inscription must be a positive integer, got {weight}",
                          r.label_text(el, "inscription")[1])  # type: ignore[index]
        w = 1 if weight is None else weight
        if s in place_names:
            key = {"normal": "inputs", "read": "reads", "inhibitor": "inhibitors", "reset": "resets"}[kind]
            specs[t][key].append((s, w))
        else:
            if kind != "normal":
                raise r.error(f"{who}: a {kind} arc must go from a place to a transition, "
                              f"not from transition '{s}' to place '{t}'", el)
            specs[s]["outputs"].append((t, w))

    net_name = display_name(net_el, net_id or _stem(filename))
    try:
        net = Net.build(
            net_name,
            [Place(*p) for p in place_specs],
            [{"name": tid, **{k: v for k, v in spec.items() if k != "resets"},
              "resets": [p for p, _ in spec["resets"]]} for tid, spec in specs.items()],
            joints=joints,
            source=r.source,
        )
    except ModelError as exc:  # everything is checked above; this is a safety net with the file named
        raise InterchangeError(exc.message, Span(filename, 1, 1), source=r.source) from None
    return net, names


def _stem(filename: str | None) -> str:
    return os.path.splitext(os.path.basename(filename))[0] if filename else "net"


def _arc_kind(r: _Reader, el: ET.Element, who: str) -> str:
    """The arc's kind from any of the spellings in use; conflicting spellings are an error."""
    spelled: list[tuple[str, ET.Element]] = []
    if el.get("type") is not None:
        spelled.append((el.get("type", ""), el))
    for c in el:
        tag = _local(c.tag)
        if tag == "type":
            value = c.get("value")
            if value is None:
                text = _child(c, "text")
                value = text.text if text is not None else ""
            spelled.append((value or "", c))
        elif tag == "arctype":
            text = _child(c, "text")
            spelled.append(((text.text if text is not None else "") or "", c))
    kinds = set()
    for raw, at in spelled:
        kind = _ARC_TYPES.get(raw.strip().lower())
        if kind is None:
            raise r.error(f"{who}: unknown arc type {raw.strip()!r} (expected one of normal, inhibitor, "
                          "reset, read, test)", at)
        kinds.add(kind)
    if len(kinds) > 1:
        raise r.error(f"{who}: conflicting arc types {sorted(kinds)}", el)
    return kinds.pop() if kinds else "normal"


# -- public reading API -----------------------------------------------------------------------------
def _read_bytes(path: str | Path) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as exc:
        raise InterchangeError(f"{path}: cannot read: {exc.strerror or exc}") from None


def parse_pnml(text: str | bytes, filename: str | None = None) -> Net:
    """Parse a PNML P/T net from its text; ``filename`` is only for messages."""
    return _read(text, filename)[0]


def read_pnml(path: str | Path) -> Net:
    """Read a PNML P/T net from a file. Place and transition names are the PNML ids."""
    return _read(_read_bytes(path), str(path))[0]


def parse_pnml_names(text: str | bytes, filename: str | None = None) -> dict[str, str]:
    """Human names (the ``<name>`` labels) of places and transitions by id; the id where there is none."""
    return _read(text, filename)[1]


def read_pnml_names(path: str | Path) -> dict[str, str]:
    """Human names of the places and transitions of a PNML file by id (the model's names)."""
    return _read(_read_bytes(path), str(path))[1]


def read_pnml_with_names(path: str | Path) -> tuple[Net, dict[str, str]]:
    """The net and its display names in one parse."""
    return _read(_read_bytes(path), str(path))


# -- export -----------------------------------------------------------------------------------------
def _attr(value: str) -> str:
    return (value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
            .replace('"', "&quot;").replace("\n", "&#10;").replace("\r", "&#13;").replace("\t", "&#9;"))


def _text(value: str) -> str:
    # A literal carriage return in content would be normalised to a line feed by the reader.
    return value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("\r", "&#13;")


def interpreted_features(net: Net) -> list[str]:
    """What P/T interchange formats cannot carry of an interpreted net: guards, signals, environment,
    final predicate; one phrase each."""
    lost = []
    guarded = [t.name for t in net.transitions if t.guard is not None]
    if guarded:
        lost.append(f"guards (on {_few(guarded)})")
    if net.signals:
        lost.append(f"signals ({_few([s.name for s in net.signals])})")
    if net.environment:
        lost.append("environment rules")
    if net.final is not None:
        lost.append("the final-marking predicate")
    return lost


def lossy_features(net: Net) -> list[str]:
    """What of ``net`` a PNML P/T net cannot carry, one phrase each; empty when export is exact."""
    lost = interpreted_features(net)
    prio = [t.name for t in net.transitions if t.priority]
    if prio:
        lost.append(f"priorities (on {_few(prio)})")
    clash = sorted({p.name for p in net.places} & {t.name for t in net.transitions})
    if clash:
        lost.append(f"names shared by a place and a transition ({_few(clash)}), since PNML ids are global")
    return lost


def _few(names: list[str], limit: int = 5) -> str:
    shown = ", ".join(f"'{n}'" for n in names[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")


def to_pnml(net: Net, *, allow_lossy: bool = False) -> str:
    """The net as a ptnet PNML document (one page, ids = names)."""
    lost = lossy_features(net)
    if lost and not allow_lossy:
        raise InterchangeError(
            f"net '{net.name}' cannot be written as PNML without loss: PNML P/T nets cannot represent "
            + "; ".join(lost) + ". Pass allow_lossy=True to drop them.")
    for name in [net.name, *net.joints, *(p.name for p in net.places), *(t.name for t in net.transitions)]:
        if _XML_INVALID.search(name):
            raise InterchangeError(f"name {name!r} holds a character XML cannot represent")

    used = {p.name for p in net.places}
    tids: list[str] = []
    for t in net.transitions:
        tid = t.name
        k = 1
        while tid in used:  # only reachable with allow_lossy: a transition named like a place
            tid = f"{t.name}__t{k}"
            k += 1
        used.add(tid)
        tids.append(tid)

    def fresh(base: str) -> str:
        ident, k = base, 1
        while ident in used:
            ident = f"{base}_{k}"
            k += 1
        used.add(ident)
        return ident

    net_id = fresh(net.name or "net")
    page_id = fresh("page0")
    out = [
        '<?xml version="1.0" encoding="utf-8"?>',
        f'<pnml xmlns="{PNML_NS}">',
        f'  <net id="{_attr(net_id)}" type="{PTNET_TYPE}">',
        f"    <name><text>{_text(net.name)}</text></name>",
    ]
    if net.joints:
        out.append(f'    <toolspecific tool="{TOOL}" version="1"><joints>'
                   + "".join(f"<joint>{_text(j)}</joint>" for j in net.joints) + "</joints></toolspecific>")
    out.append(f'    <page id="{_attr(page_id)}">')
    for p in net.places:
        body = f"<name><text>{_text(p.name)}</text></name>"
        if p.initial:
            body += f"<initialMarking><text>{p.initial}</text></initialMarking>"
        if p.capacity is not None:
            body += f"<capacity><text>{p.capacity}</text></capacity>"
        out.append(f'      <place id="{_attr(p.name)}">{body}</place>')
    for t, tid in zip(net.transitions, tids, strict=True):
        out.append(f'      <transition id="{_attr(tid)}"><name><text>{_text(t.name)}</text></name>'
                   "</transition>")
    arc_no = 0

    def arc(src: str, dst: str, weight: int, kind: str = "normal") -> None:
        nonlocal arc_no
        arc_no += 1
        body = ""
        if kind != "normal":
            body += f'<type value="{kind}"/>'
        if kind in ("inhibitor", "reset"):  # pm4py's spelling too, so pm4py does not read a normal arc
            body += f"<arctype><text>{kind}</text></arctype>"
        if weight != 1:
            body += f"<inscription><text>{weight}</text></inscription>"
        aid = fresh(f"a{arc_no}")
        out.append(f'      <arc id="{_attr(aid)}" source="{_attr(src)}" target="{_attr(dst)}">{body}</arc>')

    places = net.places
    for t, tid in zip(net.transitions, tids, strict=True):
        for p, w in t.inputs:
            arc(places[p].name, tid, w)
        for p, w in t.reads:
            arc(places[p].name, tid, w, "read")
        for p, w in t.inhibitors:
            arc(places[p].name, tid, w, "inhibitor")
        for p in t.resets:
            arc(places[p].name, tid, 1, "reset")
        for p, w in t.outputs:
            arc(tid, places[p].name, w)
    out += ["    </page>", "  </net>", "</pnml>", ""]
    return "\n".join(out)


def write_pnml(net: Net, path: str | Path, *, allow_lossy: bool = False) -> None:
    """Write ``net`` as PNML to ``path`` (UTF-8)."""
    from petrigrasp.io.output import write_rendered

    write_rendered(path, lambda: to_pnml(net, allow_lossy=allow_lossy))
