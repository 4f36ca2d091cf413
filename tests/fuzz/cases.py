"""Generated hostile cases, one generator per class of hostile input (README, "Limits of the input").

Every case is built here from a few templates and the values that hurt (deep nesting, long chains, huge
numbers, special files, outputs that are inputs, ...), so each class covers every format and command it
applies to. The promises every case is checked against are in ``harness``; a case may add the exit codes
it allows and a message its standard error must contain.
"""

from __future__ import annotations

import random
from collections.abc import Callable, Iterator

from petrigrasp.limits import MAX_NESTING
from simulator.params import BUNDLED
from tests.fuzz.harness import BAD_INPUT, Case, Fifo, Sparse, Symlink
from tests.paths import MCC, NETS, SCENARIOS

OK_OR_VIOLATED = frozenset({0, 1})
FAST = ("--max-states", "20000", "--time-budget", "5", "--quiet")  # every check case stays quick
HUGE = "9" * 5000  # beyond Python's 4300-digit integer-string limit
INT64_PLUS = str(2**63)
INT32_PLUS = str(2**31)

# -- text builders -----------------------------------------------------------------------------------


def pn(body: str, name: str = "n") -> str:
    return f"net {name}\n{body}\nend\n"


PN_SIGNAL = (
    "  signal c: bool\n  place p = 1, q\n  trans t: p -> q when {guard}\n"
    "  env c: rise when p; fall when q\n  final q\n"
)


def pnml(places: list[tuple[str, str]], transitions: list[str], arcs: list[tuple[str, str, str]]) -> str:
    """A one-page P/T PNML document: places (id, marking text), transitions, arcs (src, dst, weight)."""
    out = [
        '<?xml version="1.0"?>',
        '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml">',
        '<net id="n" type="http://www.pnml.org/version-2009/grammar/ptnet"><page id="g">',
    ]
    for pid, marking in places:
        label = f"<initialMarking><text>{marking}</text></initialMarking>" if marking else ""
        out.append(f'<place id="{pid}">{label}</place>')
    out += [f'<transition id="{t}"/>' for t in transitions]
    for i, (src, dst, weight) in enumerate(arcs):
        label = f"<inscription><text>{weight}</text></inscription>" if weight else ""
        out.append(f'<arc id="a{i}" source="{src}" target="{dst}">{label}</arc>')
    out += ["</page></net></pnml>", ""]
    return "\n".join(out)


def tina(lines: list[str]) -> str:
    return "net n\n" + "\n".join(lines) + "\n"


SCENARIO = (SCENARIOS / "scenario-1.yaml").read_text()
COMMON = (SCENARIOS / "common.yaml").read_text()
GRASP = (NETS / "grasp.pn").read_text()
TWO_FINGER = BUNDLED["two-finger"].read_text()


def scenario(extra: str = "") -> str:
    """scenario-1's text with ``extra`` appended (written to ``scenarios/``, where its include and nets
    resolve)."""
    return SCENARIO + extra


def including(name: str) -> str:
    """scenario-1's text including ``name`` after common.yaml."""
    return SCENARIO.replace("include: common.yaml", f"include: [common.yaml, {name}]")


def with_common(*pairs: str) -> dict[str, str]:
    """A scenario over a copy of common.yaml with texts replaced (old, new, old, new, ...)."""
    common = COMMON
    for old, new in zip(pairs[::2], pairs[1::2], strict=True):
        assert old in common, old
        common = common.replace(old, new)
    return {
        "scenarios/common2.yaml": common,
        "scenarios/s.yaml": SCENARIO.replace("include: common.yaml", "include: common2.yaml"),
    }


def check(path: str, *extra: str) -> tuple[str, ...]:
    return ("check", path, *FAST, *extra)


def sweep(vary: str, *extra: str, scenario: str = "scenarios/scenario-1.yaml") -> tuple[str, ...]:
    """A one-job, quiet sweep of ``scenario`` over ``vary``."""
    return ("sweep", scenario, "--vary", vary, "--jobs", "1", "--quiet", *extra)


# -- size and depth ----------------------------------------------------------------------------------


def _nested(n: int, template: str, atom: str) -> str:
    text = atom
    for _ in range(n):
        text = template.format(text)
    return text


def size_and_depth() -> Iterator[Case]:
    # long chains are flat: valid at any length
    for op in ("and", "or"):
        for n in (1000, 5000):
            chain = f" {op} ".join(["c"] * n)
            yield Case(
                f"guard-{op}-chain-{n}",
                check("n.pn"),
                {"n.pn": pn(PN_SIGNAL.format(guard=chain))},
                OK_OR_VIOLATED,
            )
            chain = f" {op} ".join(["q"] * n)
            yield Case(
                f"final-{op}-chain-{n}",
                check("n.pn"),
                {"n.pn": pn(f"  place p = 1, q\n  trans t: p -> q\n  final {chain}\n")},
                OK_OR_VIOLATED,
            )
            yield Case(
                f"property-{op}-chain-{n}",
                check("n.pn"),
                {
                    "n.pn": pn(
                        f"  place p = 1, q\n  trans t: p -> q\n  final q\n"
                        f"  property x: AG ({' or '.join(['p'] * n)} {op} q)\n"
                    )
                },
                OK_OR_VIOLATED,
            )
    # parentheses alone do not nest
    for n in (500, 5000):
        yield Case(
            f"parens-{n}",
            check("n.pn"),
            {"n.pn": pn(f"  place p = 1, q\n  trans t: p -> q\n  final {'(' * n}q{')' * n}\n")},
            OK_OR_VIOLATED,
        )
    # operators nested within the limit work, beyond it are refused where the nesting passes the limit
    templates = {
        "not": "not ({})",
        "and-or": "q and (q or ({}))",
        "plus": "(q + {})",
        "minus": "q - ({})",
        "ag": "AG ({})",
        "compare": "(({}) == q)",
    }
    for what, template in templates.items():
        for n, codes in ((MAX_NESTING // 2 - 2, OK_OR_VIOLATED), (500, BAD_INPUT), (20000, BAD_INPUT)):
            expr = _nested(n, template, "q")
            if what == "ag":
                body = f"  place p = 1, q\n  trans t: p -> q\n  final q\n  property x: {expr}\n"
            elif what in ("plus", "minus"):
                body = f"  place p = 1, q\n  trans t: p -> q\n  final ({expr}) >= 0\n"
            elif what == "compare":
                body = f"  place p = 1, q\n  trans t: p -> q\n  final {_nested(n, '(({}) == true)', 'q')}\n"
            else:
                body = f"  place p = 1, q\n  trans t: p -> q\n  final {expr}\n"
            expect = None if codes == OK_OR_VIOLATED else r"n\.pn:\d+:\d+: .*too deeply nested"
            # parsing is linear, about 0.5 s per 1000 levels of these templates (lark, 30 us a token)
            limit = 60.0 if n > 1000 else 15.0
            yield Case(
                f"nested-{what}-{n}", check("n.pn"), {"n.pn": pn(body)}, codes, expect=expect, limit_s=limit
            )
    # the same in a guard, which the coordinator compiles, and in rules blocks
    deep_guard = _nested(MAX_NESTING // 2 - 2, "c and (c or ({}))", "c")
    yield Case(
        "guard-nested-within-limit",
        check("n.pn"),
        {"n.pn": pn(PN_SIGNAL.format(guard=deep_guard))},
        OK_OR_VIOLATED,
    )
    for n, codes in ((MAX_NESTING // 2 - 2, frozenset({0})), (800, BAD_INPUT)):
        rule = _nested(n, "min({}, M_hold)", "M_hold")
        net = GRASP.replace("M = M_hold                        # (6)", f"M = {rule}  # (6)")
        assert net != GRASP
        yield Case(
            f"rules-nested-{n}",
            ("simulate", "scenarios/s.yaml"),
            {"nets/grasp.pn": net, "scenarios/s.yaml": SCENARIO},
            codes,
            expect=None if codes != BAD_INPUT else "too deeply nested",
            limit_s=60,
        )
        rule = " and ".join(["k >= 1"] * (n * 10))
        net = GRASP.replace("signal timeout = ", f"signal timeout = ({rule}) and ")
        yield Case(
            f"rules-chain-{n * 10}",
            ("check", "nets/grasp.pn", "--quiet"),
            {"nets/grasp.pn": net},
            frozenset({0}),
            limit_s=60,
        )
    # YAML: deep nesting anywhere in a scenario or a file it includes
    for n in (1000, 100000):
        yield Case(
            f"yaml-deep-list-{n}",
            ("simulate", "scenarios/s.yaml"),
            {"scenarios/s.yaml": scenario(f"\nextra: {'[' * n}1{']' * n}\n")},
            BAD_INPUT,
            expect=r"s\.yaml",
        )
        yield Case(
            f"yaml-deep-map-{n}",
            ("simulate", "scenarios/s.yaml"),
            {"scenarios/s.yaml": scenario(f"\ndescription: {'{a: ' * n}1{'}' * n}\n")},
            BAD_INPUT,
        )
        yield Case(
            f"yaml-deep-include-{n}",
            ("simulate", "scenarios/s.yaml"),
            {
                "scenarios/deep.yaml": f"x: {'[' * n}1{']' * n}\n",
                "scenarios/s.yaml": including("deep.yaml"),
            },
            BAD_INPUT,
        )
    # XML: deep nesting of PNML pages and of property-file formulas
    for n in (1000, 50000):
        deep = "".join(f"<page id='g{i}'>" for i in range(n)) + "<place id='p'/>" + "</page>" * n
        doc = (
            '<pnml xmlns="http://www.pnml.org/version-2009/grammar/pnml"><net id="n" '
            f'type="http://www.pnml.org/version-2009/grammar/ptnet">{deep}</net></pnml>'
        )
        yield Case(f"pnml-deep-pages-{n}", check("n.pnml"), {"n.pnml": doc}, frozenset({0, 1, 2}))
        formula = (
            "<negation>" * n + "<is-fireable><transition>t</transition></is-fireable>" + "</negation>" * n
        )
        props = (
            '<?xml version="1.0"?><property-set xmlns="http://mcc.lip6.fr/"><property><id>x</id>'
            f"<formula><exists-path><finally>{formula}</finally></exists-path></formula></property>"
            "</property-set>"
        )
        yield Case(
            f"formulas-deep-{n}",
            check("n.pn", "--formulas", "f.xml"),
            {"n.pn": pn("  place p = 1, q\n  trans t: p -> q\n  final q\n"), "f.xml": props},
            frozenset({0, 2}),
        )
    # a long single line and many statements
    yield Case(
        "pn-long-line",
        check("n.pn"),
        {"n.pn": "net n place " + ", ".join(f"p{i}" for i in range(20000)) + " end\n"},
        frozenset({0, 1, 2, 3}),
        limit_s=60,
    )


# -- numbers -----------------------------------------------------------------------------------------
def numbers() -> Iterator[Case]:
    values = {"huge": HUGE, "int64": INT64_PLUS, "int32": INT32_PLUS}
    for label, v in values.items():
        places = {
            "marking": f"place p = {v}\n  trans t: p -> p",
            "capacity": f"place p = 1 capacity {v}\n  trans t: p -> p",
            "weight": f"place p = 1\n  trans t: p*{v} -> p",
            "read": f"place p = 1\n  trans t: p?{v} -> p",
            "inhibitor": f"place p = 1\n  trans t: p?-{v} -> p",
            "priority": f"place p = 1\n  trans t: p -> p priority {v}",
            "negative-priority": f"place p = 1\n  trans t: p -> p priority -{v}",
            "signal-bound": f"signal s: int in 0..{v}\n  place p = 1\n  trans t: p -> p when s > 0",
            "signal-init": f"signal s: int in 0..3 = {v}\n  place p = 1\n  trans t: p -> p",
            "guard-constant": f"signal s: int in 0..3\n  place p = 1\n  trans t: p -> p when s < {v}",
            "final-constant": f"place p = 1\n  trans t: p -> p\n  final p < {v}",
        }
        for where, body in places.items():
            yield Case(
                f"pn-{where}-{label}",
                check("n.pn"),
                {"n.pn": pn("  " + body)},
                BAD_INPUT,
                expect=r"n\.pn:\d+:\d+: .*too large",
            )
        yield Case(
            f"pnml-marking-{label}",
            check("n.pnml"),
            {"n.pnml": pnml([("p", v)], ["t"], [("p", "t", ""), ("t", "p", "")])},
            BAD_INPUT,
            expect=r"n\.pnml:\d+:\d+: .*too large",
        )
        yield Case(
            f"pnml-weight-{label}",
            check("n.pnml"),
            {"n.pnml": pnml([("p", "1")], ["t"], [("p", "t", v), ("t", "p", "")])},
            BAD_INPUT,
            expect=r"n\.pnml:\d+:\d+: .*too large",
        )
        for where, line in (
            ("marking", f"pl p ({v})"),
            ("weight", f"tr t p*{v} -> p"),
            ("read", f"tr t p?{v} -> p"),
            ("inhibitor", f"tr t p?-{v} -> p"),
            ("marking-K", f"pl p ({v}K)"),
        ):
            yield Case(
                f"tina-{where}-{label}",
                check("n.net"),
                {"n.net": tina([line, "tr u p -> p"])},
                BAD_INPUT,
                expect=r"n\.net:\d+:\d+: .*too large",
            )
        props = (
            '<?xml version="1.0"?><property-set xmlns="http://mcc.lip6.fr/"><property><id>x</id>'
            "<formula><exists-path><finally><integer-le><integer-constant>"
            + v
            + "</integer-constant><tokens-count><place>p</place></tokens-count></integer-le></finally>"
            "</exists-path></formula></property></property-set>"
        )
        yield Case(
            f"formulas-constant-{label}",
            check("n.pn", "--formulas", "f.xml"),
            {"n.pn": pn("  place p = 1, q\n  trans t: p -> q\n  final q\n"), "f.xml": props},
            BAD_INPUT,
            expect=r"f\.xml:\d+:\d+: .*too large",
        )
        yield Case(
            f"rules-constant-{label}",
            ("check", "nets/grasp.pn", "--quiet"),
            {"nets/grasp.pn": GRASP.replace("param t_wait = 1.0 s", f"param t_wait = {v} s")},
            BAD_INPUT,
            expect=r"grasp\.pn:\d+:\d+: .*too large",
        )
        # YAML: integers where numbers are read, and where they are not
        for key in ("paper_scenario", "extra_key"):
            yield Case(
                f"yaml-{key}-{label}",
                ("simulate", "scenarios/s.yaml"),
                {"scenarios/s.yaml": scenario(f"\n{key}: {v}\n").replace("paper_scenario: 1\n", "")},
                BAD_INPUT,
            )
        yield Case(
            f"yaml-object-{label}",
            ("simulate", "scenarios/s.yaml"),
            {"scenarios/s.yaml": SCENARIO.replace("x_cm: 0.0", f"x_cm: {v}")},
            BAD_INPUT,
            expect=r"s\.yaml.*(object\.x_cm|line 7)",
        )
        yield Case(
            f"sweep-n-{label}",
            sweep(f"object.x_cm=0:1:{v}"),
            {},
            BAD_INPUT,
        )
        yield Case(f"joints-{label}", ("check", "nets/grasp.pn", "--joints", v, "--quiet"), {}, BAD_INPUT)
        yield Case(
            f"max-states-{label}",
            ("check", "nets/grasp.pn", "--max-states", v, "--quiet"),
            {},
            frozenset({0}) if label == "int32" else BAD_INPUT,
        )
    # floats that overflow: in scenarios (every number key), rules and sweeps
    for text in ("1.0e+400", "-1.0e+400", ".inf", ".nan", "1e400", "1.0e400"):
        for old, key in (("x_cm: 0.0", "object.x_cm"), ("radius_cm: 1.5", "object.radius_cm")):
            yield Case(
                f"yaml-float-{key}-{text}",
                ("simulate", "scenarios/s.yaml"),
                {"scenarios/s.yaml": SCENARIO.replace(old, old.split(":")[0] + ": " + text)},
                BAD_INPUT,
                expect=key.replace(".", r"\."),
            )
        for old, new, key in (
            ("M_hold: 0.01\n\nbaseline", "M_hold: {}\n\nbaseline", "coordination.params"),
            ("sample_time_s: 0.01", "sample_time_s: {}", "gripper.sample_time_s"),
            ("duration_s: 3.73", "duration_s: {}", "plan.duration_s"),
            ("contact_preload_Nm: 0.01", "contact_preload_Nm: {}", "plan.timing"),
            ("K_R_rad_per_Nm: 10.0", "K_R_rad_per_Nm: {}", "metrics.K_R_rad_per_Nm"),
            ("min_force_N: 0.8", "min_force_N: {}", "outcome.min_force_N"),
        ):
            yield Case(
                f"yaml-float-{key}-{text}",
                ("simulate", "scenarios/s.yaml"),
                with_common(old, new.format(text)),
                BAD_INPUT,
                expect=key.replace(".", r"\."),
            )
        yield Case(
            f"rules-float-{text}",
            ("check", "nets/grasp.pn", "--quiet"),
            {"nets/grasp.pn": GRASP.replace("param t_wait = 1.0 s", f"param t_wait = {text} s")},
            BAD_INPUT,
        )
        yield Case(
            f"sweep-float-{text}",
            sweep(f"object.x_cm=0:{text}:3"),
            {},
            BAD_INPUT,
        )
        yield Case(
            f"gripper-float-{text}",
            ("simulate", "scenarios/s.yaml"),
            {
                "scenarios/g.yaml": TWO_FINGER.replace("inertia_kg_m2: 5.0e-5", f"inertia_kg_m2: {text}"),
                **with_common("parameters: two-finger ", "parameters: g.yaml "),
            },
            BAD_INPUT,
            expect="inertia",
        )


# -- whole-file reads and special files --------------------------------------------------------------
def special_files() -> Iterator[Case]:
    for ext in ("pn", "pnml", "net"):
        yield Case(
            f"dev-zero-{ext}",
            ("check", "/dev/zero", "--input-format", ext, *FAST[:4]),
            {},
            BAD_INPUT,
            isolated=True,
            expect="not a regular file",
        )
        yield Case(f"fifo-{ext}", check(f"f.{ext}"), {f"f.{ext}": Fifo()}, BAD_INPUT, isolated=True)
        yield Case(
            f"directory-{ext}", check(f"d.{ext}"), {f"d.{ext}": None}, BAD_INPUT, expect="is a directory"
        )
        yield Case(f"missing-{ext}", check(f"m.{ext}"), {}, BAD_INPUT, expect="no such file")
        yield Case(f"empty-{ext}", check(f"e.{ext}"), {f"e.{ext}": b""}, BAD_INPUT, expect=r"e\." + ext)
        yield Case(f"blank-{ext}", check(f"e.{ext}"), {f"e.{ext}": b"\n \n\t\n"}, BAD_INPUT)
        yield Case(
            f"binary-{ext}",
            check(f"b.{ext}"),
            {f"b.{ext}": bytes(range(256)) * 4},
            BAD_INPUT,
            expect=rf"b\.{ext}:\d+:\d+",
        )
        yield Case(
            f"latin1-{ext}",
            check(f"l.{ext}"),
            {f"l.{ext}": "net n place p\u00e9 end".encode("latin-1")},
            BAD_INPUT,
            expect=rf"l\.{ext}:1:\d+",
        )
        yield Case(f"stdin-empty-{ext}", ("check", "-", "--input-format", ext, *FAST), {}, BAD_INPUT)
        yield Case(
            f"convert-fifo-{ext}",
            ("convert", f"f.{ext}", "o.pn"),
            {f"f.{ext}": Fifo()},
            BAD_INPUT,
            isolated=True,
        )
    bom_nets = {
        "pn": "\ufeffnet n\n  place p = 1\n  trans t: p -> p\nend\n",
        "net": "\ufeffnet n\npl p (1)\ntr t p -> p\n",
        "pnml": "\ufeff" + pnml([("p", "1")], ["t"], [("p", "t", ""), ("t", "p", "")]),
    }
    for ext, text in bom_nets.items():
        yield Case(f"bom-{ext}", check(f"b.{ext}"), {f"b.{ext}": text.encode()}, frozenset({0}))
    # scenario files and what they name: the same rules
    simulate_s = ("simulate", "scenarios/s.yaml")
    # case id prefix, command, the file that is special, the other files, what stderr names
    where: tuple[tuple[str, tuple[str, ...], str, dict[str, str], str | None], ...] = (
        ("scenario", ("simulate", "s.yaml"), "s.yaml", {}, None),
        ("include", simulate_s, "scenarios/x.yaml", {"scenarios/s.yaml": including("x.yaml")}, r"x\.yaml"),
        (
            "gripper-file",
            simulate_s,
            "scenarios/g.yaml",
            with_common("parameters: two-finger ", "parameters: g.yaml "),
            r"g\.yaml",
        ),
        (
            "net-file",
            simulate_s,
            "nets/x.pn",
            with_common("net: ../nets/grasp.pn", "net: ../nets/x.pn"),
            r"x\.pn",
        ),
        ("formulas", check("nets/grasp.pn", "--formulas", "f.xml"), "f.xml", {}, r"f\.xml"),
    )
    for what, spec in (
        ("fifo", Fifo()),
        ("directory", None),
        ("binary", bytes(range(256)) * 4),
        ("dev-zero", Symlink("/dev/zero")),
    ):
        for prefix, argv, special, others, expect in where:
            yield Case(
                f"{prefix}-{what}", argv, {special: spec, **others}, BAD_INPUT, isolated=True, expect=expect
            )
    yield Case(
        "scenario-bom",
        ("simulate", "scenarios/s.yaml"),
        {"scenarios/s.yaml": "\ufeff" + SCENARIO},
        frozenset({0}),
    )
    yield Case(
        "scenario-latin1",
        ("simulate", "scenarios/s.yaml"),
        {"scenarios/s.yaml": (SCENARIO + "# caf\u00e9\n").encode("latin-1")},
        BAD_INPUT,
        expect=r"s\.yaml:\d+:\d+",
    )
    # larger than the input limit: a sparse file costs nothing to make
    yield Case("pn-too-large", check("big.pn"), {"big.pn": Sparse(65 << 20)}, BAD_INPUT, expect="larger than")
    yield Case(
        "yaml-too-large",
        ("simulate", "s.yaml"),
        {"s.yaml": Sparse(65 << 20)},
        BAD_INPUT,
        expect="larger than",
    )


# -- memory per net ----------------------------------------------------------------------------------
def memory() -> Iterator[Case]:
    n = 20000
    chain = "\n".join(f"  trans t{i}: p{i} -> p{i + 1}" for i in range(n - 1))
    places = "  place p0 = 1, " + ", ".join(f"p{i}" for i in range(1, n))
    yield Case(
        "net-20000-places",
        ("check", "n.pn", "--time-budget", "20", "--quiet"),
        {"n.pn": pn(places + "\n" + chain)},
        frozenset({0, 1, 3}),
        isolated=True,
        limit_s=90,
    )
    yield Case(
        "net-20000-places-pnml",
        ("convert", "n.pn", "n.pnml"),
        {"n.pn": pn(places + "\n" + chain)},
        frozenset({0}),
        outputs=("n.pnml",),
        limit_s=60,
    )
    for hi in ("1000000000", "2147483647", "100000"):
        body = f"  signal s: int in 0..{hi}\n  place p = 1, q\n  trans t: p -> q when s > 3\n  final q\n"
        yield Case(
            f"signal-domain-{hi}",
            check("n.pn"),
            {"n.pn": pn(body)},
            frozenset({0, 1, 2, 3}),
            isolated=True,
            limit_s=30,
        )
    yield Case(
        "signal-domains-product",
        check("n.pn"),
        {
            "n.pn": pn(
                "".join(f"  signal s{i}: int in 0..9\n" for i in range(12))
                + "  place p = 1, q\n  trans t: p -> q when s0 > 3\n  final q\n"
            )
        },
        frozenset({0, 1, 2, 3}),
        isolated=True,
        limit_s=30,
    )
    yield Case(
        "joints-64-template",
        ("check", "nets/grasp.pn", "--joints", "64", *FAST[:4], "--quiet"),
        {},
        frozenset({0, 1, 3}),
        isolated=True,
        limit_s=60,
    )


# -- YAML alias bombs --------------------------------------------------------------------------------
def _bomb(levels: int, width: int) -> str:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * width) + "]")
    return "\n".join(lines) + "\n"


def alias_bombs() -> Iterator[Case]:
    bomb = _bomb(9, 10)  # 10^9 nodes from 1 KB
    yield Case(
        "yaml-bomb-scenario",
        ("simulate", "scenarios/s.yaml"),
        {"scenarios/s.yaml": SCENARIO + bomb},
        BAD_INPUT,
        isolated=True,
        expect="alias",
        limit_s=30,
    )
    yield Case(
        "yaml-bomb-description",
        ("simulate", "scenarios/s.yaml"),
        {
            "scenarios/s.yaml": SCENARIO.replace('description: "object as planned"', "description: *a8")
            + bomb.replace("a0: &a0", "x0: &a0")
        },
        BAD_INPUT,
        isolated=True,
        limit_s=30,
    )
    yield Case(
        "yaml-bomb-include",
        ("simulate", "scenarios/s.yaml"),
        {
            "scenarios/b.yaml": bomb,
            "scenarios/s.yaml": including("b.yaml"),
        },
        BAD_INPUT,
        isolated=True,
        expect=r"b\.yaml",
        limit_s=30,
    )
    yield Case(
        "yaml-bomb-gripper",
        ("simulate", "scenarios/s.yaml"),
        {
            "scenarios/g.yaml": TWO_FINGER
            + "\nbomb:\n"
            + "".join("  " + x + "\n" for x in bomb.splitlines()),
            **with_common("parameters: two-finger ", "parameters: g.yaml "),
        },
        BAD_INPUT,
        isolated=True,
        expect=r"g\.yaml",
        limit_s=30,
    )
    yield Case(
        "yaml-bomb-sweep",
        sweep("object.x_cm=0:0.1:2", scenario="scenarios/s.yaml"),
        {"scenarios/s.yaml": SCENARIO + bomb},
        BAD_INPUT,
        isolated=True,
        limit_s=30,
    )
    # a few aliases are fine: anchors for shared parts
    yield Case(
        "yaml-small-alias",
        ("simulate", "scenarios/s.yaml"),
        {
            "scenarios/s.yaml": SCENARIO.replace("object:\n  radius_cm", "object: &o\n  radius_cm")
            + "plan:\n  object: *o\n"
        },
        frozenset({0, 2}),
    )


# -- time --------------------------------------------------------------------------------------------
def time_budgets() -> Iterator[Case]:
    budget = r"budget|--time-budget"
    # 1e-6 kg against 1e7 N/m: some 55,000 integration steps a sample
    light_stiff = "y_cm: 4.75\n  mass_kg: 1.0e-6\n  k_F_N_per_m: 1.0e+7"
    stiff = {"scenarios/s.yaml": SCENARIO.replace("y_cm: 4.75", light_stiff)}
    yield Case(
        "stiff-light-object",
        ("simulate", "scenarios/s.yaml", "--time-budget", "1"),
        stiff,
        frozenset({2, 3}),
        expect=budget,
        limit_s=10,
    )
    yield Case(
        "tiny-inertia",
        ("simulate", "scenarios/s.yaml"),
        {
            "scenarios/g.yaml": TWO_FINGER.replace("inertia_kg_m2: 5.0e-5", "inertia_kg_m2: 1.0e-30"),
            **with_common("parameters: two-finger ", "parameters: g.yaml "),
        },
        frozenset({2, 3}),
        expect=budget,
        limit_s=10,
    )
    yield Case(
        "many-samples",
        ("simulate", "scenarios/s.yaml"),
        with_common("sample_time_s: 0.01 ", "sample_time_s: 0.0001 ", "duration_s: 3.73", "duration_s: 600"),
        frozenset({2, 3}),
        expect=budget,
        limit_s=10,
    )
    yield Case(
        "long-hold",
        ("simulate", "scenarios/s.yaml"),
        with_common(
            "  duration_s: 3.73 ",
            "  # ",
            "contact_preload_Nm: 0.01",
            "contact_preload_Nm: 0.01\n    hold_s: 5000",
        ),
        frozenset({2, 3}),
        expect="600|budget",
        limit_s=10,
    )
    yield Case(
        "sweep-stiff",
        sweep("object.k_F_N_per_m=1e6:1e7:2", "--time-budget", "1", scenario="scenarios/s.yaml"),
        {"scenarios/s.yaml": SCENARIO.replace("y_cm: 4.75", "y_cm: 4.75\n  mass_kg: 1.0e-6")},
        frozenset({2, 3}),
        expect=budget,
        limit_s=10,
    )
    yield Case(
        "compare-stiff",
        ("compare", "scenarios/s.yaml", "--time-budget", "1"),
        stiff,
        frozenset({2, 3}),
        expect=budget,
        limit_s=10,
    )
    yield Case(
        "unbounded-trivial",
        ("check", "u.pn", "--quiet"),
        {"u.pn": pn("  place p\n  trans t: -> p")},
        frozenset({1}),
        expect=None,
        limit_s=5,
    )
    yield Case(
        "unbounded-pump",
        ("check", "u.pn", "--quiet"),
        {"u.pn": pn("  place a = 1, b, c\n  trans t: a -> a, b\n  trans u: b -> c")},
        frozenset({1}),
        limit_s=5,
    )
    yield Case(
        "unbounded-pnml",
        ("check", "u.pnml", "--quiet"),
        {"u.pnml": pnml([("p", "")], ["t"], [("t", "p", "")])},
        frozenset({1}),
        limit_s=5,
    )
    yield Case(
        "unbounded-tina",
        ("check", "u.net", "--quiet"),
        {"u.net": tina(["pl p", "tr t -> p"])},
        frozenset({1}),
        limit_s=5,
    )


# -- output safety -----------------------------------------------------------------------------------
def outputs() -> Iterator[Case]:
    same = "is also an input|same file|an input"
    yield Case(
        "dot-is-input",
        ("check", "n.pn", "--dot", "n.pn", "--quiet"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p")},
        BAD_INPUT,
        expect=same,
    )
    yield Case(
        "dot-rg-is-input",
        ("check", "n.pn", "--dot", "x.dot", "--quiet"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p"), "x.rg.dot": "precious"},
        frozenset({0}),
        outputs=("x.dot", "x.rg.dot"),
    )
    yield Case(
        "dot-is-formulas",
        ("check", "nets/grasp.pn", "--formulas", "f.xml", "--dot", "f.xml"),
        {"f.xml": "<property-set/>"},
        BAD_INPUT,
        expect=same,
    )
    yield Case(
        "convert-onto-itself",
        ("convert", "n.pn", "n.pn"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p")},
        BAD_INPUT,
        expect=same,
    )
    yield Case(
        "convert-onto-itself-link",
        ("convert", "n.pn", "l.pn"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p"), "l.pn": Symlink("n.pn")},
        BAD_INPUT,
        expect=same,
    )
    yield Case(
        "convert-onto-itself-dotted",
        ("convert", "n.pn", "./sub/../n.pn"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p"), "sub": None},
        BAD_INPUT,
        expect=same,
    )
    for what, read in (
        ("scenario", "scenarios/scenario-1.yaml"),
        ("included", "scenarios/common.yaml"),
        ("net", "nets/grasp.pn"),
    ):
        yield Case(
            f"trace-is-{what}",
            ("simulate", "scenarios/scenario-1.yaml", "--trace", read),
            {},
            BAD_INPUT,
            expect=same,
        )
    yield Case(
        "plot-is-scenario",
        ("simulate", "scenarios/scenario-1.yaml", "--plot", "scenarios/scenario-1.yaml"),
        {},
        BAD_INPUT,
    )
    yield Case(
        "trace-is-plot",
        ("simulate", "scenarios/scenario-1.yaml", "--trace", "x.png", "--plot", "x.png"),
        {},
        BAD_INPUT,
    )
    for opt in ("--csv", "--plot"):
        yield Case(
            f"sweep{opt}-is-scenario",
            sweep("object.x_cm=0:0.1:2", opt, "scenarios/scenario-1.yaml"),
            {},
            BAD_INPUT,
            expect=same,
        )
        yield Case(
            f"sweep{opt}-is-net",
            sweep("object.x_cm=0:0.1:2", opt, "nets/uncoordinated.pn"),
            {},
            BAD_INPUT,
            expect=same,
        )
    yield Case(
        "plot-dir-is-file",
        ("compare", "scenarios/scenario-1.yaml", "--plot-dir", "scenarios/common.yaml"),
        {},
        BAD_INPUT,
    )
    # output paths checked before the run
    for cmd in (
        ("simulate", "scenarios/scenario-1.yaml", "--plot"),
        ("simulate", "scenarios/scenario-1.yaml", "--trace"),
    ):
        for target, why in (
            ("nodir/x.{}", "no such directory|does not exist"),
            ("ro/x.{}", "ermission|writable"),
            ("adir", "directory"),
        ):
            ext = "png" if cmd[-1] == "--plot" else "csv"
            yield Case(
                f"{cmd[0]}{cmd[-1]}-{target.split('/')[0]}",
                (*cmd, target.format(ext)),
                {"ro": None, "adir": None},
                BAD_INPUT,
                expect=why,
                readonly=("ro",),
                limit_s=3,
            )
    for ext in ("xyz", "txt", ""):
        yield Case(
            f"plot-extension-{ext or 'none'}",
            ("simulate", "scenarios/scenario-1.yaml", "--plot", f"fig.{ext}" if ext else "fig"),
            {},
            BAD_INPUT,
            expect="extension|format",
            limit_s=3,
        )
        yield Case(
            f"sweep-plot-extension-{ext or 'none'}",
            sweep("object.x_cm=0:0.1:2", "--plot", f"fig.{ext}" if ext else "fig"),
            {},
            BAD_INPUT,
            expect="extension|format",
            limit_s=3,
        )
    yield Case(
        "sweep-csv-nodir",
        sweep("object.x_cm=0:0.1:2", "--csv", "ro/x.csv"),
        {"ro": None},
        BAD_INPUT,
        readonly=("ro",),
        limit_s=3,
    )
    yield Case(
        "convert-ro",
        ("convert", "n.pn", "ro/n.pnml"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p"), "ro": None},
        BAD_INPUT,
        readonly=("ro",),
        expect=r"ro/n\.pnml",
    )
    yield Case(
        "convert-into-dir",
        ("convert", "n.pn", "d.pnml"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p"), "d.pnml": None},
        BAD_INPUT,
        expect=r"d\.pnml",
    )
    yield Case(
        "dot-into-dir",
        ("check", "n.pn", "--dot", "d.dot", "--quiet"),
        {"n.pn": pn("  place p = 1\n  trans t: p -> p"), "d.dot": None},
        BAD_INPUT,
        expect=r"d\.dot",
    )
    # a failing run leaves nothing behind; a refused conversion writes nothing
    yield Case(
        "failed-check-no-dot",
        ("check", "n.pn", "--dot", "o.dot", "--quiet"),
        {"n.pn": "net n place p = 1 trans t: p -> x end"},
        BAD_INPUT,
        outputs=("o.dot",),
    )
    yield Case(
        "lossy-convert-no-output", ("convert", "nets/grasp.pn", "g.net"), {}, BAD_INPUT, outputs=("g.net",)
    )
    yield Case(
        "failed-simulate-no-trace",
        ("simulate", "scenarios/s.yaml", "--trace", "t.csv", "--plot", "t.png"),
        {"scenarios/s.yaml": SCENARIO.replace("radius_cm: 1.5", "radius_cm: -1")},
        BAD_INPUT,
        outputs=("t.csv", "t.png"),
    )
    yield Case(
        "existing-output-kept-on-failure",
        ("convert", "bad.pn", "o.pnml"),
        {"bad.pn": "net n place p = 1 trans t: p -> x end", "o.pnml": "old"},
        BAD_INPUT,
        outputs=("o.pnml",),
    )
    # successful runs write whole files
    yield Case(
        "check-dot-ok",
        ("check", "n.pn", "--dot", "o.dot", "--quiet"),
        {"n.pn": pn("  place p = 1, q\n  trans t: p -> q\n  trans u: q -> p")},
        frozenset({0}),
        outputs=("o.dot", "o.rg.dot"),
    )
    yield Case(
        "simulate-outputs-ok",
        ("simulate", "scenarios/scenario-1.yaml", "--trace", "o.csv", "--plot", "o.png"),
        {},
        frozenset({0}),
        outputs=("o.csv", "o.png"),
        limit_s=60,
    )
    yield Case(
        "convert-ok",
        ("convert", "nets/grasp.pn", "o.pnml", "--allow-lossy"),
        {},
        frozenset({0}),
        outputs=("o.pnml",),
    )
    yield Case(
        "stdout-full",
        ("convert", "nets/grasp.pn", "-", "--format", "pn", "--allow-lossy"),
        {},
        BAD_INPUT,
        isolated=True,
        stdout_path="/dev/full",
        expect="No space left|stdout",
    )


# -- accepted when it should not be ------------------------------------------------------------------
def accepted() -> Iterator[Case]:
    for joints in ("-1", "0", "-", ",", "a,,b", "a,a", "1a", " ", "65", ",".join(f"j{i}" for i in range(65))):
        yield Case(
            f"joints-{joints[:12]!r}",
            ("check", "nets/grasp.pn", "--joints", joints, "--quiet"),
            {},
            BAD_INPUT,
        )
    yield Case(
        "joints-long-name", ("check", "nets/grasp.pn", "--joints", "x" * 200, "--quiet"), {}, frozenset({0})
    )
    yield Case(
        "participating-twice",
        ("simulate", "scenarios/s.yaml"),
        with_common("rules: table_I\n", "rules: table_I\n  participating: [thumb, thumb]\n"),
        BAD_INPUT,
        expect="participating",
    )
    yield Case(
        "over-twice",
        ("simulate", "scenarios/s.yaml"),
        with_common("rules: table_I\n", "rules: table_I\n  over: [thumb, thumb]\n"),
        BAD_INPUT,
        expect="over",
    )
    for value in ("[a, b]", "{a: 1}", "12", "true", "''"):
        yield Case(
            f"description-{value}",
            ("simulate", "scenarios/s.yaml"),
            {"scenarios/s.yaml": SCENARIO.replace('"object as planned"', value)},
            frozenset({2}) if value != "''" else frozenset({0, 2}),
            expect=None if value == "''" else "description",
        )
    for value in ("[a]", "{a: 1}", "12", "''"):
        yield Case(
            f"name-{value}",
            ("simulate", "scenarios/s.yaml"),
            {"scenarios/s.yaml": f"name: {value}\n" + SCENARIO},
            BAD_INPUT,
            expect="name",
        )
    # the same answer for an empty net in every format
    for ext, text in (
        ("pn", ""),
        ("pn", "# nothing\n"),
        ("net", ""),
        ("net", "net n\n"),
        ("net", "# nothing\n"),
        ("pnml", ""),
        ("pnml", pnml([], [], [])),
    ):
        yield Case(
            f"empty-net-{ext}-{len(text)}",
            check(f"e.{ext}"),
            {f"e.{ext}": text},
            BAD_INPUT,
            expect="no place|no net|no element",
        )
        yield Case(
            f"empty-net-convert-{ext}-{len(text)}",
            ("convert", f"e.{ext}", "o.pn"),
            {f"e.{ext}": text},
            BAD_INPUT,
            outputs=("o.pn",),
        )
    # sweep values out of range are refused before the grid runs
    for spec in (
        "object.radius_cm=1:100:3",
        "object.x_cm=0:500:3",
        "object.mass_kg=-1:1:3",
        "object.mu_static=0:20:2",
        "object.k_F_N_per_m=0:1e9:2",
        "object.radius_cm=1.5:1.5:1",
    ):
        codes = frozenset({0}) if spec.endswith("1.5:1") else BAD_INPUT
        yield Case(
            f"sweep-range-{spec}",
            sweep(spec, "--csv", "o.csv", "--plot", "o.png"),
            {},
            codes,
            outputs=("o.csv", "o.png", "o-summary.md"),
            limit_s=3 if codes == BAD_INPUT else 30,
        )
    yield Case(
        "sweep-jobs-0",
        ("sweep", "scenarios/scenario-1.yaml", "--vary", "object.x_cm=0:1:2", "--jobs", "0"),
        {},
        BAD_INPUT,
    )
    yield Case(
        "sweep-jobs-huge",
        ("sweep", "scenarios/scenario-1.yaml", "--vary", "object.x_cm=0:1:2", "--jobs", HUGE),
        {},
        BAD_INPUT,
    )
    yield Case(
        "sweep-jobs-many",
        (
            "sweep",
            "scenarios/scenario-1.yaml",
            "--vary",
            "object.x_cm=0:1:2",
            "--jobs",
            "100000",
            "--csv",
            "o.csv",
            "--plot",
            "o.png",
            "--quiet",
        ),
        {},
        frozenset({0, 2}),
        outputs=("o.csv", "o.png", "o-summary.md"),
        limit_s=60,
    )
    yield Case(
        "time-budget-tiny",
        ("check", "nets/grasp.pn", "--time-budget", "1e-300", "--quiet"),
        {},
        frozenset({0, 3}),
    )
    for option in ("--max-states", "--time-budget"):
        for value in ("0", "-1", "nan", "inf", "1e999", "x"):
            yield Case(f"check{option}-{value}", ("check", "nets/grasp.pn", option, value), {}, BAD_INPUT)


# -- messages that blame the wrong spot -----------------------------------------------------------------
def messages() -> Iterator[Case]:
    # an unknown name is blamed on its own key in the including file, not on the included file's net
    unknown = (
        ("net-name", "net_name: nosuch", "net_name"),
        ("rules", "rules: nosuch", "rules"),
        ("param", "params:\n    M_hld: 1", r"params\.M_hld"),
    )
    for name, added, key in unknown:
        yield Case(
            f"blame-unknown-{name}",
            ("simulate", "scenarios/s.yaml"),
            {"scenarios/s.yaml": SCENARIO + f"coordination:\n  {added}\n"},
            BAD_INPUT,
            expect=rf"s\.yaml:\d+: coordination\.{key}",
        )
    yield Case(
        "blame-gripper-directory",
        ("simulate", "scenarios/s.yaml"),
        {"scenarios/gdir": None, **with_common("parameters: two-finger ", "parameters: gdir ")},
        BAD_INPUT,
        expect="is a directory",
    )
    yield Case(
        "blame-net-directory",
        ("simulate", "scenarios/s.yaml"),
        {"nets/d.pn": None, **with_common("net: ../nets/grasp.pn", "net: ../nets/d.pn")},
        BAD_INPUT,
        expect="is a directory",
    )
    yield Case(
        "blame-include-directory",
        ("simulate", "scenarios/s.yaml"),
        {
            "scenarios/d": None,
            "scenarios/s.yaml": including("d"),
        },
        BAD_INPUT,
        expect="is a directory",
    )
    yield Case("blame-scenario-directory", ("simulate", "scenarios"), {}, BAD_INPUT, expect="is a directory")
    yield Case(
        "blame-formulas-directory",
        check("nets/grasp.pn", "--formulas", "nets"),
        {},
        BAD_INPUT,
        expect="is a directory",
    )
    yield Case(
        "blame-latin1-pn-position",
        check("l.pn"),
        {"l.pn": b"net n\n  place p = 1\n  trans t\xe9: p -> p\nend\n"},
        BAD_INPUT,
        expect=r"l\.pn:3:10",
    )


# -- random mutations of valid inputs ---------------------------------------------------------------
_TOKENS = (
    "(",
    ")",
    "[",
    "]",
    "->",
    "*",
    "?",
    "?-",
    ",",
    ":",
    ";",
    "and",
    "not",
    "end",
    "net",
    "place",
    "trans",
    "when",
    "=",
    "-",
    HUGE[:40],
    "1e999",
    "\x00",
    "\ufeff",
    "\u00e9",
    "'",
    '"',
    "{",
    "}",
    "<",
    ">",
    "&",
    "&a",
    "*a",
    "!!python/object:os.system",
    "\n",
    "\t",
    "  ",
    "0",
    "-1",
    "9" * 30,
)


def _mutate(text: str, rng: random.Random) -> str:
    for _ in range(rng.randint(1, 4)):
        kind = rng.randrange(5)
        i = rng.randrange(len(text) + 1)
        if kind == 0:
            text = text[:i]  # truncated
        elif kind == 1:
            j = min(len(text), i + rng.randint(1, 40))
            text = text[:i] + text[j:]  # a piece deleted
        elif kind == 2:
            text = text[:i] + rng.choice(_TOKENS) + text[i:]  # a token inserted
        elif kind == 3:
            j = min(len(text), i + rng.randint(1, 200))
            text = text[:i] + text[i:j] * rng.randint(2, 5) + text[j:]  # a piece repeated
        else:
            lines = text.splitlines(keepends=True)
            rng.shuffle(lines)
            text = "".join(lines)
    return text


def mutations(seed: int = 15, per_file: int = 12) -> Iterator[Case]:
    rng = random.Random(seed)
    sources = {
        "grasp.pn": GRASP,
        "swim.pnml": (MCC / "SwimmingPool-PT-01.pnml").read_text(),
        "tina.net": tina(["pl p (2)", "pl q", "tr t p*2 -> q", "tr u q?1 p?-3 -> p", "pr t > u"]),
    }
    for name, text in sources.items():
        for i in range(per_file):
            yield Case(f"mutated-{name}-{i}", check(name), {name: _mutate(text, rng)}, limit_s=15)
            if i % 3 == 0:
                yield Case(
                    f"mutated-convert-{name}-{i}",
                    ("convert", name, "out.pnml", "--allow-lossy"),
                    {name: _mutate(text, rng)},
                    outputs=("out.pnml",),
                )
    for i in range(per_file):
        yield Case(
            f"mutated-scenario-{i}",
            ("simulate", "scenarios/s.yaml", "--format", "json"),
            {
                "scenarios/s.yaml": _mutate(SCENARIO, rng),
                "scenarios/common.yaml": _mutate(COMMON, rng) if i % 2 else COMMON,
            },
            limit_s=60,
        )


GENERATORS: dict[str, Callable[[], Iterator[Case]]] = {
    "size_and_depth": size_and_depth,
    "numbers": numbers,
    "special_files": special_files,
    "memory": memory,
    "alias_bombs": alias_bombs,
    "time_budgets": time_budgets,
    "outputs": outputs,
    "accepted": accepted,
    "messages": messages,
    "mutations": mutations,
}


def all_cases() -> list[Case]:
    cases = [c for gen in GENERATORS.values() for c in gen()]
    ids = [c.id for c in cases]
    assert len(set(ids)) == len(ids), sorted({i for i in ids if ids.count(i) > 1})
    return cases
