"""PNML (ISO/IEC 15909-2, ``ptnet``) import and export, written so that P/T readers read what is meant.

Import reads every ``<page>`` (nested too), resolves ``referencePlace``/``referenceTransition`` chains to
their targets, and understands the usual non-standard extensions for inhibitor, reset and read arcs
(``<arc type="...">`` as TAPAAL writes it, a ``<type value="..."/>`` child, pm4py's ``<arctype>``) and
``<capacity>``. An inhibitor arc of weight w is enabled below w tokens, except one spelt only as pm4py's
``<arctype>``, which is read as pm4py reads it ("the place is empty"), with a warning. Markings and
weights are read as their writers write them (``_Reader.integer``): ISO ``<text>``, PIPE's and JARP's
``<value>`` (PIPE 5's ``Default,N``; PIPE's capacity 0 is "no limit"), a bare label, an attribute;
PIPE's coloured token classes are refused as high-level. TAPAAL 1.x's arc elements are read where the
net is untimed; time constraints and transport arcs are refused. Tags are matched by local name, so the
2009 grammar namespace or none at all both work.
A node's model name is its **id** (the contest's formulas name ids); the ``<name>`` labels, which need not
be unique, are kept beside the net in a :class:`PnmlLayout` with the graphics and the net id.

Export writes one page of what a P/T reader understands:

- a read arc of weight ``r`` beside an input arc of weight ``i`` (0 if none) and an output arc of weight
  ``o`` becomes an input arc of weight ``max(i, r)`` and an output arc of weight ``o + max(i, r) - i``.
  The reachability graph is the same; what is lost for other readers is the arc kind, so two
  transitions reading one place look as if they competed for it (concurrency semantics), and a step
  semantics would differ. A ``petrigrasp`` tool-specific note on the transition gives the read arcs back
  to this reader;
- inhibitor arcs of weight 1 (enabled iff the place is empty) are written under the PNML extension for
  reset/inhibitor nets (net type :data:`INHIBITOR_TYPE`), spelt both as TAPAAL's ``type="inhibitor"``
  attribute and as pm4py's ``<arctype><text>inhibitor</text></arctype>``; both readers honour them;
- inhibitor arcs of other weights (pm4py reads every inhibitor arc as "no token"), reset arcs (TAPAAL has
  none), capacities, priorities, guards, signals, environment rules and the final predicate are refused
  unless ``allow_lossy=True`` (``--allow-lossy``): then inhibitor arcs keep their weight (TAPAAL and this
  reader honour it) and the rest is dropped.

Ids are XML NCNames: a name that is not one (``p[thumb]``, ``2x``) gets a safe id, keeps its text in
``<name>`` and is given back by a ``petrigrasp`` tool-specific note, so reading our own file returns the
net that was written. On PNML to PNML (:func:`to_pnml` with the ``layout`` read from the source) the net
id, the ``<name>`` labels and the graphics of nodes, names and arcs are kept.
"""

from __future__ import annotations

import itertools
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from petrigrasp.errors import InterchangeError, ModelError, Span
from petrigrasp.io.formats import source_name
from petrigrasp.limits import integer
from petrigrasp.model.expr import BoolOp, Compare, Const, Expr, PlaceRef
from petrigrasp.model.net import Net, Place
from petrigrasp.sources import decode_xml, read_bytes

if TYPE_CHECKING:  # pragma: no cover - annotations only: reading needs no pathlib import at start-up
    from pathlib import Path

PNML_NS = "http://www.pnml.org/version-2009/grammar/pnml"
PTNET_TYPE = "http://www.pnml.org/version-2009/grammar/ptnet"
# The net type of the PNML extension for P/T nets with inhibitor (and reset) arcs, by J. M. E. M. van der
# Werf (pnml.org, version 2009): a net with inhibitor arcs does not claim to be a plain ptnet.
INHIBITOR_TYPE = "http://www.pnml.org/version-2009/extensions/resetinhibitorptnet"
TOOL = "petrigrasp"

HIGH_LEVEL_MESSAGE = "coloured (high-level) PNML is not supported; petrigrasp reads P/T nets (ptnet)"
_HL_TYPE_MARKERS = ("symmetricnet", "hlpn", "pt-hlpng", "highlevelnet", "hlcorestructure")
# Labels that only occur in high-level nets, by the element that carries them.
_HL_LABELS = {
    "place": {"type", "hlinitialMarking"},
    "arc": {"hlinscription"},
    "transition": {"condition"},
}
# The children of each element this reader reads (or knows to carry nothing for a P/T net: PIPE's
# orientation and rate, TAPAAL's arc paths); any other is a warning, so nothing is dropped unsaid.
KNOWN_CHILDREN = {
    "place": {"name", "initialMarking", "capacity"},
    "transition": {"name", "orientation", "rate", "timed", "infiniteServer", "priority"},
    "arc": {"inscription", "type", "arctype", "arcpath", "tagged"},
}
# Attributes read, or that only place a node on the canvas or name a player of a TAPAAL game (which does
# not change what can fire); any other attribute of a place, transition or arc is said not to be read.
_LAYOUT_ATTRIBUTES = {"displayName", "nameOffsetX", "nameOffsetY", "positionX", "positionY", "angle"}
KNOWN_ATTRIBUTES = {
    "place": {"id", "name", "initialMarking", "capacity", "invariant"},
    "transition": {"id", "name", "infiniteServer", "urgent", "player", "priority", "guard"},
    "arc": {"id", "source", "target", "type", "inscription", "weight", "transition"},
}
# what a net or page holds besides its nodes and arcs that this reader reads or knows to be no part of a
# P/T net's behaviour (names, graphics, tools' notes, PIPE's free-text <labels>)
_NET_CHILDREN = {"name", "graphics", "toolspecific", "finalmarkings", "token", "labels"}
_ARC_TYPES = {
    "": "normal",
    "normal": "normal",
    "regular": "normal",
    "inhibitor": "inhibitor",
    "reset": "reset",
    "read": "read",
    "test": "read",
}
_INT = re.compile(r"\s*([+-]?\d+)\s*")  # int() alone would accept "1_000"
_XML_INVALID = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")
_NCNAME = re.compile(r"[A-Za-z_][A-Za-z0-9._-]*")  # the ASCII part of XML's NCName: safe for every tool


@dataclass(frozen=True)
class NodeLayout:
    """A place's or transition's ``<name>`` label and graphics (serialized ``<graphics>`` elements)."""

    label: str | None = None
    graphics: str | None = None
    label_graphics: str | None = None


@dataclass(frozen=True)
class PnmlLayout:
    """What a PNML file holds beside the net, kept on PNML to PNML.

    ``places`` and ``transitions`` by model name; ``arcs`` by ``(direction, place, transition, kind)``
    with direction ``"in"`` (place to transition) or ``"out"`` and kind ``normal``, ``inhibitor``,
    ``reset`` or ``read``.
    """

    net_id: str | None = None
    places: Mapping[str, NodeLayout] = field(default_factory=dict)
    transitions: Mapping[str, NodeLayout] = field(default_factory=dict)
    arcs: Mapping[tuple[str, str, str, str], str] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()  # what the reader met and did not read, file:line first

    def names(self) -> dict[str, str]:
        """Display names by model name: the ``<name>`` label, else the model name (places first, so a
        transition named like a place has the last word)."""
        return {n: lay.label or n for nodes in (self.places, self.transitions) for n, lay in nodes.items()}


def _xml(el: ET.Element) -> str:
    """``el`` as XML text without namespaces and without whitespace-only text (a reader that takes any
    text child of ``<name>`` for the name, as pm4py does, must not find indentation)."""
    attrs = "".join(f' {_local(k)}="{_attr(v)}"' for k, v in el.attrib.items())
    text = _text(el.text) if el.text and el.text.strip() else ""
    body = text + "".join(_xml(c) for c in el)
    tag = _local(el.tag)
    return f"<{tag}{attrs}>{body}</{tag}>" if body else f"<{tag}{attrs}/>"


def _local(tag: object) -> str:
    return tag.rpartition("}")[2] if isinstance(tag, str) else ""


def _children(el: ET.Element, name: str) -> Iterator[ET.Element]:
    return (c for c in el if _local(c.tag) == name)


def _child(el: ET.Element, name: str) -> ET.Element | None:
    return next(_children(el, name), None)


class _Reader:
    """One PNML document being read; knows how to point at an element for an error."""

    def __init__(self, data: bytes | str, filename: str | None) -> None:
        if isinstance(data, bytes):
            data = decode_xml(data, filename)
        self.data = data
        self.filename = filename
        self.warnings: list[str] = []
        self.source = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
        self._order: dict[ET.Element, int] | None = None
        self._starts: list[tuple[int, int]] | None = None
        try:
            self.root = ET.fromstring(data)
        except ET.ParseError as exc:
            line, col = exc.position
            text = re.sub(r": line \d+, column \d+$", "", str(exc))
            raise InterchangeError(
                f"malformed XML: {text}", Span(filename, line, col + 1), source=self.source
            ) from None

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

    def integer(
        self,
        el: ET.Element,
        label: str,
        what: str,
        owner: str,
        *,
        least: int = 0,
        attribute: str | None = None,
    ) -> int | None:
        """The integer of a label, at least ``least``; None when the label is absent. Read as the writers
        write it: ISO ``<label><text>N</text></label>``; PIPE's and JARP's ``<label><value>N</value>``,
        PIPE 5's ``<value>Default,N</value>`` (token classes: only the uncoloured ``Default`` is a P/T
        count; any other class is a coloured net, refused); a bare ``<label>N</label>``; and the
        attribute ``label="N"`` (or ``attribute``) on the element. A label present whose value none of
        these reads is refused: a count read as 0 would be a silent misread."""
        lab = _child(el, label)
        if lab is None:
            for name in (label, attribute):
                raw = el.get(name) if name else None
                if raw is not None:
                    return self.number(raw, el, what, owner, least=least)
            return None
        text = _child(lab, "text")
        if text is not None:
            return self.number(text.text or "", text, what, owner, least=least)
        value = _child(lab, "value")
        if value is not None:
            return self.pipe_value(value, what, owner, least)
        if (lab.text or "").strip() and not len(lab):
            return self.number(lab.text or "", lab, what, owner, least=least)
        if all(_local(c.tag) in ("graphics", "toolspecific") for c in lab) and not (lab.text or "").strip():
            return None  # an empty label, as some editors write for the default
        raise self.error(
            f"{owner}: the <{label}> holds no value this reader understands (expected "
            f"<text>N</text>, <value>N</value> or a number)",
            lab,
        )

    def pipe_value(self, value: ET.Element, what: str, owner: str, least: int) -> int:
        """PIPE's ``<value>``: ``N``, or PIPE 5's token classes ``Default,N[,Class,M ...]``."""
        raw = (value.text or "").strip()
        if "," not in raw:
            return self.number(raw, value, what, owner, least=least)
        parts = [p.strip() for p in raw.split(",")]
        if len(parts) % 2:
            raise self.error(
                f"{owner}: {what} {raw!r}: expected token classes and counts in pairs (PIPE 5: Default,N)",
                value,
            )
        counts = dict(zip(parts[::2], parts[1::2], strict=True))
        coloured = sorted(
            c for c, n in counts.items() if c != "Default" and self.number(n, value, what, owner)
        )
        if coloured:
            raise self.high_level(
                f"{owner}: {what} holds tokens of the classes {', '.join(coloured)} (PIPE coloured tokens)",
                value,
            )
        return self.number(counts.get("Default", "0"), value, what, owner, least=least)

    def number(self, raw: str, at: ET.Element, what: str, owner: str, *, least: int = 0) -> int:
        m = _INT.fullmatch(raw)
        if m is None:
            raise self.error(f"{owner}: {what} {raw.strip()!r} is not an integer", at)
        try:
            value = integer(m.group(1), what)
        except ValueError as exc:
            raise self.error(f"{owner}: {exc}", at) from None
        if value < least:
            raise self.error(
                f"{owner}: {what} must be a positive integer, got {value}"
                if least
                else f"{owner}: negative {what} {value}",
                at,
            )
        return value

    def high_level(self, why: str, el: ET.Element | None) -> InterchangeError:
        return self.error(f"{HIGH_LEVEL_MESSAGE} ({why})", el)

    def warn(self, message: str, el: ET.Element) -> None:
        span = self.span(el)
        self.warnings.append(f"{span.file}:{span.line}: {message}" if span.file else message)

    def check_labels(self, el: ET.Element, kind: str, ident: str) -> None:
        """Reject the labels and ``<structure>`` terms that only high-level nets have; warn of every other
        child (``KNOWN_CHILDREN``) and attribute (``KNOWN_ATTRIBUTES``) this reader does not read, of a
        data Petri net's guard and of a TAPAAL priority."""
        hl = _HL_LABELS.get(kind, set())
        known = KNOWN_CHILDREN.get(kind, set())
        if kind == "transition" and el.get("guard") is not None:
            self.warn(
                f"transition '{ident}': its guard {el.get('guard')!r} (a data Petri net) is not read: the "
                "net is read without it, with the behaviours the guard would forbid",
                el,
            )
        known_attributes = KNOWN_ATTRIBUTES.get(kind, set()) | _LAYOUT_ATTRIBUTES
        for attribute, value in el.attrib.items():
            if _local(attribute) not in known_attributes:
                self.warn(f"{kind} '{ident}': the attribute {_local(attribute)}={value!r} is not read", el)
        if kind == "transition" and el.get("priority", "0") != "0":
            self.warn(f"transition '{ident}': its priority {el.get('priority')!r} is not read", el)
        for c in el:
            tag = _local(c.tag)
            if tag in ("toolspecific", "graphics"):
                continue
            if tag in hl:
                raise self.high_level(f"{kind} '{ident}' has a <{tag}> label", c)
            if tag not in known:
                self.warn(
                    f"{kind} '{ident}': <{tag}> is not read (petrigrasp reads P/T nets: "
                    f"{', '.join(sorted(known))})",
                    c,
                )
            for d in c.iter():
                if _local(d.tag) == "structure":
                    raise self.high_level(f"{kind} '{ident}' has a <structure> term", d)


def _ours(el: ET.Element) -> Iterator[ET.Element]:
    """The children of ``el``'s petrigrasp tool-specific notes."""
    return (c for ts in _children(el, "toolspecific") if ts.get("tool") == TOOL for c in ts)


def _read(data: bytes | str, filename: str | None, choose: str | None = None) -> tuple[Net, PnmlLayout]:
    r = _Reader(data, filename)
    root = r.root
    if _local(root.tag) == "net":
        nets = [root]  # tolerate a bare <net> document
    elif _local(root.tag) != "pnml":
        raise r.error(f"not a PNML document: the root element is <{_local(root.tag)}>, expected <pnml>", root)
    else:  # nets, also inside the <module> wrappers of modular PNML
        nets = [
            n
            for c in root
            for n in (
                [c] if _local(c.tag) == "net" else _children(c, "net") if _local(c.tag) == "module" else []
            )
        ]
    if not nets:
        raise r.error("no <net> element in the PNML document", root)
    _tapn_document(r, root)
    ids = [n.get("id") or "" for n in nets]
    if choose is not None:
        if choose not in ids:
            from petrigrasp.errors import did_you_mean

            raise InterchangeError(
                f"{filename}: no net '{choose}' in the PNML document (it holds {', '.join(map(repr, ids))})",
                hint=did_you_mean(choose, ids),
            )
        nets = [nets[ids.index(choose)]]
    elif len(nets) > 1:
        raise r.error(
            f"the PNML document holds {len(nets)} nets ({', '.join(map(repr, ids))}); choose one "
            "with --net-name ID",
            nets[1],
        )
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
            raise r.error(
                f"duplicate id '{ident}' (first used by the <{kinds[ident]}> at line {first.line})", el
            )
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
            elif tag in TAPAAL_ARCS:  # TAPAAL 1.x and its engine: untimed ones read, timed refused
                _untimed(r, child, "inscription", "[0,inf)", f"<{tag}>")
                arcs.append(child)
            elif tag == "transportArc":
                raise r.error(
                    "<transportArc>: TAPAAL's transport arcs move tokens with their ages, a "
                    "timed-arc net; petrigrasp reads P/T nets",
                    child,
                )
            elif tag in ("declaration", "declarations"):
                raise r.high_level(f"<{tag}> of sorts and variables", child)
            elif (
                tag == "token"
                and (child.get("id") or "Default") != "Default"
                and child.get("enabled", "true") != "false"
            ):
                raise r.high_level(f"PIPE token class '{child.get('id')}' (coloured tokens)", child)
            elif tag == "toolspecific" and child.get("tool") == TOOL and len(stack) == 1:
                joints = tuple(
                    (j.text or "").strip()
                    for js in _children(child, "joints")
                    for j in _children(js, "joint")
                )
            elif tag not in _NET_CHILDREN:
                r.warn(f"<{tag}> in the net is not read (petrigrasp reads P/T nets)", child)
        else:
            stack.pop()

    # Model names: the id, or the name a petrigrasp note gives where the id had to differ from it.
    model: dict[str, str] = {}

    def node(el: ET.Element, kind: str) -> tuple[str, NodeLayout]:
        ident = el.get("id", "")
        r.check_labels(el, kind, ident)
        name = next((c.text or "" for c in _ours(el) if _local(c.tag) == "modelName"), ident)
        model[ident] = name
        found = r.label_text(el, "name")
        label = found[0].strip() if found is not None else ""
        graphics = _child(el, "graphics")
        name_el = _child(el, "name")
        label_graphics = None if name_el is None else _child(name_el, "graphics")
        return name, NodeLayout(
            label or None,
            None if graphics is None else _xml(graphics),
            None if label_graphics is None else _xml(label_graphics),
        )

    place_layout: dict[str, NodeLayout] = {}
    place_specs: list[Place] = []
    for el in places:
        name, lay = node(el, "place")
        place_layout[name] = lay
        owner = f"place '{el.get('id')}'"
        _untimed(r, el, "invariant", "<inf", owner)  # TAPAAL's age invariant: "< inf" is none
        initial = r.integer(el, "initialMarking", "initial marking", owner) or 0
        capacity = r.integer(el, "capacity", "capacity", owner)
        cap = _child(el, "capacity")
        if capacity == 0 and cap is not None and _child(cap, "value") is not None:
            capacity = None  # PIPE writes <capacity><value>0</value> on every place for "no limit"
        if capacity is not None and initial > capacity:
            raise r.error(f"{owner}: initial marking {initial} exceeds its capacity {capacity}", el)
        place_specs.append(Place(name, initial, capacity))
    if len(place_layout) < len(place_specs):
        _duplicate_names(r, places, model, "place")

    transition_layout: dict[str, NodeLayout] = {}
    for el in transitions:
        name, lay = node(el, "transition")
        transition_layout[name] = lay
    if len(transition_layout) < len(transitions):
        _duplicate_names(r, transitions, model, "transition")

    resolved: dict[str, str] = {}

    def resolve(ident: str) -> str:
        """Follow reference nodes to the place or transition they stand for."""
        chain: list[str] = []
        cur = ident
        while kinds.get(cur) in ("referencePlace", "referenceTransition") and cur not in resolved:
            if cur in chain:
                cycle = " -> ".join([*chain[chain.index(cur) :], cur])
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
                raise r.error(
                    f"<{kinds[link]}> '{link}' refers to '{end}', which is a {kinds[end]}, not a {want}",
                    refs[link],
                )
            resolved[link] = end
        return end

    for ident in refs:
        resolve(ident)

    # Arcs by transition id and kind, as place id -> weight (duplicate arcs add up).
    specs: dict[str, dict[str, dict[str, int]]] = {
        el.get("id", ""): {"inputs": {}, "outputs": {}, "reads": {}, "inhibitors": {}, "resets": {}}
        for el in transitions
    }
    arc_layout: dict[tuple[str, str, str, str], str] = {}
    for el in arcs:
        aid = el.get("id")
        src, dst = el.get("source"), el.get("target")
        who = f"arc '{aid}'" if aid is not None else f"arc {src!r} -> {dst!r}"
        r.check_labels(el, "arc", aid or "")
        ends = []
        for role, node_id in (("source", src), ("target", dst)):
            if node_id is None:
                raise r.error(f"{who} has no {role} attribute", el)
            if node_id not in kinds:
                raise r.error(f"{who}: {role} '{node_id}' is not a node of the net", el)
            end = resolve(node_id)
            if kinds[end] not in ("place", "transition"):
                raise r.error(f"{who}: {role} '{node_id}' is a <{kinds[end]}>, not a place or transition", el)
            ends.append(end)
        s, t = ends
        if kinds[s] == kinds[t]:
            raise r.error(
                f"{who} connects two {kinds[s]}s ('{s}' -> '{t}'); arcs join a place and a transition", el
            )
        tapaal = TAPAAL_ARCS.get(_local(el.tag)) or _tapn_arc(r, el, who)
        kind = tapaal or _arc_kind(r, el, who)
        if tapaal is not None:  # their inscription is the (untimed) interval; the weight an attribute
            w = r.number(el.get("weight", "1"), el, "weight", who, least=1)
        else:
            w = r.integer(el, "inscription", "inscription", who, least=1, attribute="weight") or 1
        if kind == "inhibitor" and w > 1 and _pm4py_inhibitor(el):
            # pm4py writes and reads every <arctype> inhibitor arc as "the place is empty", whatever its
            # inscription; TAPAAL's type="inhibitor" (also written by petrigrasp) means "fewer than w"
            r.warn(
                f"{who}: an inhibitor arc spelt as pm4py's <arctype> is read as pm4py reads it, enabled "
                f"only when the place is empty; its inscription {w} is not read",
                el,
            )
            w = 1
        if kinds[s] == "place":
            key = {"normal": "inputs", "read": "reads", "inhibitor": "inhibitors", "reset": "resets"}[kind]
            arc_key = ("in", model[s], model[t], kind)
            specs[t][key][s] = specs[t][key].get(s, 0) + w
        else:
            if kind != "normal":
                raise r.error(
                    f"{who}: a {kind} arc must go from a place to a transition, "
                    f"not from transition '{s}' to place '{t}'",
                    el,
                )
            arc_key = ("out", model[t], model[s], kind)
            specs[s]["outputs"][t] = specs[s]["outputs"].get(t, 0) + w
        graphics = _child(el, "graphics")
        if graphics is not None:
            arc_layout.setdefault(arc_key, _xml(graphics))

    for el in transitions:
        _restore_reads(r, el, specs[el.get("id", "")], kinds)
    if not places:  # as the net language and Tina's format say of a net without places
        raise r.error(f"net '{net_id}' declares no places", net_el)

    net_name = (r.label_text(net_el, "name") or ("", net_el))[0].strip() or net_id or _stem(filename)

    def by_name(arcs: dict[str, int]) -> dict[str, int]:
        return {model[p]: w for p, w in arcs.items()}

    final = _final_markings(r, net_el, kinds, model, [p.name for p in place_specs])
    try:
        net = Net.build(
            net_name,
            place_specs,
            [
                {
                    "name": model[tid],
                    "inputs": by_name(spec["inputs"]),
                    "outputs": by_name(spec["outputs"]),
                    "reads": by_name(spec["reads"]),
                    "inhibitors": by_name(spec["inhibitors"]),
                    "resets": [model[p] for p in spec["resets"]],
                }
                for tid, spec in specs.items()
            ],
            joints=joints,
            final=final,
            source=r.source,
        )
    except ModelError as exc:  # everything is checked above; this is a safety net with the file named
        raise InterchangeError(exc.message, Span(filename, 1, 1), source=r.source) from None
    _pipe_timing(r, transitions)
    return net, PnmlLayout(net_id or None, place_layout, transition_layout, arc_layout, tuple(r.warnings))


def _pipe_timing(r: _Reader, transitions: list[ET.Element]) -> None:
    """PIPE's ``<timed>`` and ``<priority>``: immediate transitions fire before timed ones, and higher
    priorities before lower, so a net that mixes them has fewer behaviours than its P/T net; refused.
    All timed, or all immediate at one priority, is the P/T net's reachability."""
    timed: set[str] = set()
    priority: set[str] = set()
    for el in transitions:
        for label, seen in (("timed", timed), ("priority", priority)):
            lab = _child(el, label)
            value = _child(lab, "value") if lab is not None else None
            if value is not None:
                seen.add((value.text or "").strip().lower())
    if len(timed) > 1:
        raise r.error(
            "the net mixes PIPE's timed and immediate transitions: immediate ones fire first, a "
            "behaviour the P/T net does not have",
            transitions[0],
        )
    if len(priority) > 1 and timed != {"true"}:
        raise r.error(
            f"PIPE priorities {sorted(priority)} differ: higher ones fire first, a behaviour the "
            "P/T net does not have",
            transitions[0],
        )


def _final_markings(
    r: _Reader, net_el: ET.Element, kinds: dict[str, str], model: dict[str, str], places: list[str]
) -> Expr | None:
    """A workflow net's ``<finalmarkings>`` (ProM, pm4py) as the net's declared final markings: the
    marking reached is one of them exactly (a place not listed holds no token), as ``final`` in ``.pn``.
    None when the net declares none."""
    block = _child(net_el, "finalmarkings")
    if block is None:
        return None
    options: list[Expr] = []
    for marking in _children(block, "marking"):
        counts = dict.fromkeys(places, 0)
        for p in _children(marking, "place"):
            ref = p.get("idref")
            if ref is None or kinds.get(ref) != "place":
                raise r.error(f"<finalmarkings>: '{ref}' is not a place of the net", p)
            counts[model[ref]] += r.integer(p, "text", "final marking", f"place '{ref}'") or 0
        options.append(
            BoolOp("and", tuple(Compare("==", PlaceRef(n), Const(c)) for n, c in counts.items()))
            if len(counts) > 1
            else Compare("==", PlaceRef(places[0]), Const(counts[places[0]]))
        )
    if not options:
        return None
    return options[0] if len(options) == 1 else BoolOp("or", tuple(options))


def _duplicate_names(r: _Reader, els: list[ET.Element], model: dict[str, str], kind: str) -> None:
    first: dict[str, ET.Element] = {}
    for el in els:
        name = model[el.get("id", "")]
        if name in first:
            raise r.error(
                f"{kind} '{el.get('id')}' has the model name '{name}' of the {kind} at line "
                f"{r.span(first[name]).line}",
                el,
            )
        first[name] = el


def _restore_reads(
    r: _Reader, el: ET.Element, spec: dict[str, dict[str, int]], kinds: dict[str, str]
) -> None:
    """Undo the P/T form of read arcs that a petrigrasp note on transition ``el`` records (module
    docstring): input ``max(i, r)`` and output ``o + max(i, r) - i`` become input ``i``, read ``r`` and
    output ``o``. A file whose arcs no longer fit the note (edited by another tool) is an error."""
    tid = el.get("id", "")
    for note in _ours(el):
        if _local(note.tag) != "read":
            continue
        pid = note.get("place", "")
        if kinds.get(pid) != "place":
            raise r.error(f"transition '{tid}': the read arc note names '{pid}', which is not a place", note)
        weight = r.number(note.get("weight", ""), note, "read weight", f"transition '{tid}'", least=1)
        consumed = r.number(note.get("input", "0"), note, "input weight", f"transition '{tid}'")
        both = max(weight, consumed)
        written_in, written_out = spec["inputs"].get(pid, 0), spec["outputs"].get(pid, 0)
        if written_in != both or written_out < both - consumed:
            raise r.error(
                f"transition '{tid}': the arcs with place '{pid}' (in {written_in}, out "
                f"{written_out}) do not fit its read arc note (read {weight}, input {consumed}); "
                "was the file edited?",
                note,
            )
        for key, value in (("inputs", consumed), ("outputs", written_out - (both - consumed))):
            if value:
                spec[key][pid] = value
            else:
                spec[key].pop(pid, None)
        spec["reads"][pid] = spec["reads"].get(pid, 0) + weight


def _stem(filename: str | None) -> str:
    return os.path.splitext(os.path.basename(filename))[0] if filename and filename != "<stdin>" else "net"


# TAPAAL 1.x (and its verification engine's) arc elements and the arc kind each is
TAPAAL_ARCS = {"inputArc": "normal", "outputArc": "normal", "inhibitorArc": "inhibitor"}


# TAPAAL 3's .tapn arc types (an attribute of <arc>): an input arc with its age interval, an inhibitor arc
TAPN_ARCS = {"timed": "normal", "tapnInhibitor": "inhibitor"}


def _tapn_arc(r: _Reader, el: ET.Element, who: str) -> str | None:
    """The kind of a .tapn arc, its interval checked to constrain nothing; None for other arcs."""
    kind = el.get("type", "")
    if kind == "transport":
        raise r.error(
            f"{who}: a transport arc moves tokens with their ages, a timed-arc net; petrigrasp reads "
            "P/T nets",
            el,
        )
    if kind == "normal" and el.get("weight") is not None and _child(el, "inscription") is None:
        return "normal"  # a .tapn output arc: its inscription attribute is "1", its weight the attribute
    if kind not in TAPN_ARCS:
        return None
    _untimed(r, el, "inscription", "[0,inf)", who)
    return TAPN_ARCS[kind]


def _tapn_document(r: _Reader, root: ET.Element) -> None:
    """What a TAPAAL document holds beside its nets: components joined by shared nodes are refused (their
    meaning is the composition), a query is said not to be checked."""
    for child in root:
        tag = _local(child.tag)
        if tag in ("shared-place", "shared-transition"):
            raise r.error(
                f"<{tag}> '{child.get('name')}': TAPAAL composes the components through it; petrigrasp "
                "reads one net (export the composed net from TAPAAL as PNML)",
                child,
            )
        if tag == "query":
            r.warn(
                f"TAPAAL query '{child.get('name')}' ({child.get('query')}) is not checked; give it to "
                "check as --require or a formula file",
                child,
            )


def _untimed(r: _Reader, el: ET.Element, attribute: str, untimed: str, what: str) -> None:
    """A TAPAAL time constraint that constrains nothing (``[0,inf)``, ``< inf``), else a refusal."""
    raw = el.get(attribute)
    if raw is not None and raw.replace(" ", "").lower() not in (untimed, untimed.replace("inf", "infinity")):
        raise r.error(
            f"{what}: {attribute} {raw!r} is a time constraint (a timed-arc net); petrigrasp reads "
            f"P/T nets, where only {untimed!r} means nothing",
            el,
        )


def _pm4py_inhibitor(el: ET.Element) -> bool:
    """An inhibitor arc spelt only as pm4py spells it (``<arctype>``, no TAPAAL ``type`` attribute)."""
    return el.get("type") is None and any(_local(c.tag) == "arctype" for c in el)


def _arc_kind(r: _Reader, el: ET.Element, who: str) -> str:
    """The arc's kind from any of the spellings in use; conflicting spellings are an error."""
    spelled: list[tuple[str, ET.Element]] = []
    if el.get("type") is not None:
        spelled.append((el.get("type", ""), el))
    for c in el:
        tag = _local(c.tag)
        if tag in ("type", "arctype"):  # <type value=".."/>, <type><text>..</text></type>, <arctype>..
            text = _child(c, "text")
            value = c.get("value") if tag == "type" else None
            if value is None:
                value = text.text if text is not None else c.text
            spelled.append((value or "", c))
    kinds = set()
    for raw, at in spelled:
        kind = _ARC_TYPES.get(raw.strip().lower())
        if kind is None:
            raise r.error(
                f"{who}: unknown arc type {raw.strip()!r} (expected one of normal, inhibitor, "
                "reset, read, test)",
                at,
            )
        kinds.add(kind)
    if len(kinds) > 1:
        raise r.error(f"{who}: conflicting arc types {sorted(kinds)}", el)
    return kinds.pop() if kinds else "normal"


# -- public reading API -----------------------------------------------------------------------------
def parse_pnml(text: str | bytes, filename: str | None = None, net: str | None = None) -> Net:
    """Parse a PNML P/T net from its text; ``filename`` is only for messages; ``net``: the id of one net
    of a document that holds several."""
    return _read(text, filename, net)[0]


def read_pnml(path: str | Path, net: str | None = None) -> Net:
    """Read a PNML P/T net from a file (``-``: standard input). Place and transition names are the ids."""
    return _read(read_bytes(path), source_name(path), net)[0]


def parse_pnml_document(
    text: str | bytes, filename: str | None = None, net: str | None = None
) -> tuple[Net, PnmlLayout]:
    """The net and what the file holds beside it (ids, labels, graphics) in one parse."""
    return _read(text, filename, net)


def read_pnml_document(path: str | Path, net: str | None = None) -> tuple[Net, PnmlLayout]:
    """:func:`parse_pnml_document` of a file (``-``: standard input)."""
    return _read(read_bytes(path), source_name(path), net)


def parse_pnml_names(text: str | bytes, filename: str | None = None) -> dict[str, str]:
    """Human names (the ``<name>`` labels) of places and transitions by model name; the name itself
    where there is no label."""
    return _read(text, filename)[1].names()


def read_pnml_names(path: str | Path) -> dict[str, str]:
    """Human names of the places and transitions of a PNML file by model name."""
    return read_pnml_document(path)[1].names()


def read_pnml_with_names(path: str | Path) -> tuple[Net, dict[str, str]]:
    """The net and its display names in one parse."""
    net, layout = read_pnml_document(path)
    return net, layout.names()


# -- export -----------------------------------------------------------------------------------------
def _attr(value: str) -> str:
    return (
        value.replace("&", "&amp;")
        .replace("<", "&lt;")
        .replace(">", "&gt;")
        .replace('"', "&quot;")
        .replace("\n", "&#10;")
        .replace("\r", "&#13;")
        .replace("\t", "&#9;")
    )


def _text(value: str) -> str:
    # A literal carriage return in content would be normalised to a line feed by the reader.
    return value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("\r", "&#13;")


FINAL_PREDICATE = "the final-marking predicate"


def interpreted_features(net: Net) -> list[str]:
    """What P/T interchange formats cannot carry of an interpreted net: guards, signals, environment
    rules, final predicate; one phrase each."""
    lost = []
    guarded = [t.name for t in net.transitions if t.guard is not None]
    if guarded:
        lost.append(f"guards (on {few(guarded)})")
    if net.signals:
        lost.append(f"signals ({few([s.name for s in net.signals])})")
    if net.environment:
        lost.append("environment rules")
    if net.final is not None:
        lost.append(FINAL_PREDICATE)
    return lost


def final_markings(net: Net) -> list[dict[str, int]] | None:
    """The net's ``final`` predicate as exact markings, when it is one (an ``or`` of markings, each an
    ``and`` of ``place == count`` over every place, as a workflow net's ``<finalmarkings>`` read back);
    None when it is none or any other predicate (which PNML cannot carry)."""
    e = net.final
    if e is None:
        return None
    names = {p.name for p in net.places}
    options = e.operands if isinstance(e, BoolOp) and e.op == "or" else (e,)
    out = []
    for o in options:
        terms = o.operands if isinstance(o, BoolOp) and o.op == "and" else (o,)
        marking: dict[str, int] = {}
        for t in terms:
            if not (
                isinstance(t, Compare)
                and t.op == "=="
                and isinstance(t.left, PlaceRef)
                and isinstance(t.right, Const)
                and type(t.right.value) is int
            ):
                return None
            name, count = t.left.name, t.right.value
            if name in marking:
                return None
            marking[name] = count
        if set(marking) != names:
            return None
        out.append(marking)
    return out


def lossy_features(net: Net) -> list[str]:
    """What of ``net`` a PNML file cannot carry so that P/T readers read it as meant (module docstring),
    one phrase each; empty when export is exact."""
    lost = [
        x for x in interpreted_features(net) if not (x == FINAL_PREDICATE and final_markings(net) is not None)
    ]  # <finalmarkings> holds it
    prio = [t.name for t in net.transitions if t.priority]
    if prio:
        lost.append(f"priorities (on {few(prio)})")
    caps = [p.name for p in net.places if p.capacity is not None]
    if caps:
        lost.append(f"place capacities (on {few(caps)})")
    resets = [t.name for t in net.transitions if t.resets]
    if resets:
        lost.append(f"reset arcs (on {few(resets)}; TAPAAL has none)")
    heavy = [t.name for t in net.transitions if any(w > 1 for _, w in t.inhibitors)]
    if heavy:
        lost.append(
            f"inhibitor arcs of weight above 1 (on {few(heavy)}: pm4py reads every inhibitor arc as "
            "'the place is empty')"
        )
    return lost


def lossy_message(net: Net, target: str, lost: list[str], then: str = "without them") -> str:
    """The refusal of a lossy conversion: what would be lost, and the flag that accepts the loss."""
    return (
        f"net '{net.name}' cannot be written {target}: {'; '.join(lost)}. "
        f"Pass --allow-lossy to write it {then}"
    )


def few(names: list[str], limit: int = 5) -> str:
    """Up to ``limit`` quoted names, and how many more."""
    shown = ", ".join(f"'{n}'" for n in names[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")


def _safe_id(name: str) -> str:
    ident = re.sub(r"[^A-Za-z0-9._-]", "_", name)
    return ident if _NCNAME.fullmatch(ident) else "_" + ident


def _fresh(base: str, used: set[str]) -> str:
    ident, k = base, 1
    while ident in used:
        k += 1
        ident = f"{base}_{k}"
    used.add(ident)
    return ident


def _node_ids(net: Net) -> tuple[list[str], set[str]]:
    """Ids of the places, then the transitions: the name itself where it is an NCName not yet taken
    (reserved first, so no generated id can take it), else a safe id made from it."""
    names = [p.name for p in net.places] + [t.name for t in net.transitions]
    used: set[str] = set()
    verbatim = []
    for n in names:
        keep = _NCNAME.fullmatch(n) is not None and n not in used
        if keep:
            used.add(n)
        verbatim.append(keep)
    return [n if keep else _fresh(_safe_id(n), used) for n, keep in zip(names, verbatim, strict=True)], used


def _name_label(text: str, graphics: str | None) -> str:
    return f"<name><text>{_text(text)}</text>{graphics or ''}</name>"


def _note(parts: list[str]) -> str:
    return f'<toolspecific tool="{TOOL}" version="1">{"".join(parts)}</toolspecific>' if parts else ""


def to_pnml(net: Net, *, allow_lossy: bool = False, layout: PnmlLayout | None = None) -> str:
    """The net as a one-page PNML document that P/T readers read as meant (module docstring).

    ``layout`` (from :func:`read_pnml_document`) gives the net id, the ``<name>`` labels and the graphics
    to keep; without it the labels are the model names.
    """
    lost = lossy_features(net)
    if lost and not allow_lossy:
        heavy = any(w > 1 for t in net.transitions for _, w in t.inhibitors)
        raise InterchangeError(
            lossy_message(
                net,
                "as PNML that P/T readers read as meant",
                lost,
                "without them"
                + (
                    " (inhibitor arcs then keep their weight, which TAPAAL and petrigrasp honour)"
                    if heavy
                    else ""
                ),
            )
        )
    layout = layout or PnmlLayout()
    texts = [
        net.name,
        *net.joints,
        *(p.name for p in net.places),
        *(t.name for t in net.transitions),
        *(lay.label or "" for nodes in (layout.places, layout.transitions) for lay in nodes.values()),
    ]
    for name in texts:
        if _XML_INVALID.search(name):
            raise InterchangeError(f"name {name!r} holds a character XML cannot represent")

    ids, used = _node_ids(net)
    pids, tids = ids[: len(net.places)], ids[len(net.places) :]
    net_id = _fresh(_safe_id(layout.net_id or net.name or "net"), used)
    page_id = _fresh("page0", used)
    net_type = INHIBITOR_TYPE if any(t.inhibitors for t in net.transitions) else PTNET_TYPE
    out = [
        '<?xml version="1.0" encoding="utf-8"?>',
        f'<pnml xmlns="{PNML_NS}">',
        f'  <net id="{_attr(net_id)}" type="{net_type}">',
        f"    <name><text>{_text(net.name)}</text></name>",
    ]
    if net.joints:
        out.append(
            "    "
            + _note(["<joints>" + "".join(f"<joint>{_text(j)}</joint>" for j in net.joints) + "</joints>"])
        )
    out.append(f'    <page id="{_attr(page_id)}">')

    def model_name(name: str, ident: str) -> list[str]:
        return [] if name == ident else [f"<modelName>{_text(name)}</modelName>"]

    for p, pid in zip(net.places, pids, strict=True):
        lay = layout.places.get(p.name, NodeLayout())
        body = _name_label(lay.label or p.name, lay.label_graphics)
        if p.initial:
            body += f"<initialMarking><text>{p.initial}</text></initialMarking>"
        body += (lay.graphics or "") + _note(model_name(p.name, pid))
        out.append(f'      <place id="{_attr(pid)}">{body}</place>')
    for t, tid in zip(net.transitions, tids, strict=True):
        lay = layout.transitions.get(t.name, NodeLayout())
        consumed = dict(t.inputs)
        notes = [
            f'<read place="{_attr(pids[i])}" weight="{w}"'
            + (f' input="{consumed[i]}"' if i in consumed else "")
            + "/>"
            for i, w in t.reads
        ]
        body = _name_label(lay.label or t.name, lay.label_graphics) + (lay.graphics or "")
        out.append(
            f'      <transition id="{_attr(tid)}">{body}{_note(model_name(t.name, tid) + notes)}</transition>'
        )

    arc_no = itertools.count(1)

    def arc(src: str, dst: str, weight: int, graphics: str | None, inhibitor: bool = False) -> None:
        # TAPAAL reads the type attribute, pm4py the <arctype> label
        kind = ' type="inhibitor"' if inhibitor else ""
        body = f"<inscription><text>{weight}</text></inscription>" if weight != 1 else ""
        body += "<arctype><text>inhibitor</text></arctype>" if inhibitor else ""
        body += graphics or ""
        aid = _fresh(f"a{next(arc_no)}", used)
        out.append(
            f'      <arc id="{aid}" source="{_attr(src)}" target="{_attr(dst)}"{kind}'
            + (f">{body}</arc>" if body else "/>")
        )

    places = net.places
    for t, tid in zip(net.transitions, tids, strict=True):
        inputs, reads, outputs = dict(t.inputs), dict(t.reads), dict(t.outputs)
        for i in sorted(inputs.keys() | reads.keys()):  # read weight r: in max(i, r), out raised by as much
            key = ("in", places[i].name, t.name)
            arc(
                pids[i],
                tid,
                max(inputs.get(i, 0), reads.get(i, 0)),
                layout.arcs.get((*key, "normal")) or layout.arcs.get((*key, "read")),
            )
        for i, w in t.inhibitors:
            arc(pids[i], tid, w, layout.arcs.get(("in", places[i].name, t.name, "inhibitor")), inhibitor=True)
        for i in sorted(outputs.keys() | reads.keys()):
            w = outputs.get(i, 0) + max(inputs.get(i, 0), reads.get(i, 0)) - inputs.get(i, 0)
            if w:
                arc(tid, pids[i], w, layout.arcs.get(("out", places[i].name, t.name, "normal")))
    out.append("    </page>")
    finals = final_markings(net)
    if finals:
        out.append("    <finalmarkings>")
        for m in finals:
            marked = "".join(
                f'<place idref="{_attr(pids[i])}"><text>{m[p.name]}</text></place>'
                for i, p in enumerate(net.places)
                if m[p.name]
            )
            out.append(f"      <marking>{marked}</marking>")
        out.append("    </finalmarkings>")
    out += ["  </net>", "</pnml>", ""]
    return "\n".join(out)


def write_pnml(
    net: Net, path: str | Path, *, allow_lossy: bool = False, layout: PnmlLayout | None = None
) -> None:
    """Write ``net`` as PNML to ``path`` (UTF-8; ``-``: standard output)."""
    from petrigrasp.io.output import write_rendered

    write_rendered(path, lambda: to_pnml(net, allow_lossy=allow_lossy, layout=layout))
