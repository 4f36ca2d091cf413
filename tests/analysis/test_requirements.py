"""Every ``--require`` property is enforced on both analysis paths: the P/T path (reachability graph)
and the sampled path of nets with signals. Each net below is small enough to see the answer by hand."""

from __future__ import annotations

import pytest

from petrigrasp.analysis.check import run_check
from petrigrasp.analysis.result import REQUIREMENTS, CheckOptions, parse_require
from petrigrasp.dsl import loads
from petrigrasp.errors import InputError
from petrigrasp.model import fire_sequence

# property -> (P/T net violating it, net with signals violating it); comments say why
VIOLATING = {
    # a token loops on `a` and adds one to `p` each time
    "bounded": ("net u place a = 1, p trans t: a -> a, p end", None),
    # {b} enables nothing (P/T); with C true once the net is stuck in {b} whatever C does (sampled)
    "deadlock-free": (
        "net d place a = 1, b trans t: a -> b end",
        "net d signal C: bool place a = 1, b trans t: a -> b when C end",
    ),
    # t fires once and never again
    "live": (
        "net l place a = 1, b trans t: a -> b trans u: b -> b end",
        "net l signal C: bool place a = 1, b trans t: a -> b when C trans u: b -> b when false end",
    ),
    # u needs two tokens in b, which never holds more than one
    "quasi-live": (
        "net q place a = 1, b trans t: a -> b trans u: b*2 -> a end",
        "net q signal C: bool place a = 1, b trans t: a -> b when C trans u: b -> a when C and not C end",
    ),
    # two tokens in a
    "safe": (
        "net s place a = 2, b trans t: a -> b trans u: b -> a end",
        "net s signal C: bool place a = 2, b trans t: a -> b when C trans u: b -> a when not C end",
    ),
    # once in b, the initial marking {a} never comes back
    "reversible": (
        "net r place a = 1, b trans t: a -> b trans u: b -> b end",
        "net r signal C: bool place a = 1, b trans t: a -> b when C end",
    ),
}
# a mutex-like cycle satisfies every property on both paths
GOOD = (
    "net g place a = 1, b trans t: a -> b trans u: b -> a end",
    "net g signal C: bool place a = 1, b trans t: a -> b when C trans u: b -> a when not C end",
)


def check(text: str, require: str):
    return run_check(loads(text), CheckOptions(max_states=2_000, require=parse_require(require)))


CASES = [
    (prop, path, text)
    for prop, texts in VIOLATING.items()
    for path, text in zip(("pt", "sampled"), texts, strict=True)
    if text is not None
]


@pytest.mark.parametrize(("prop", "path", "text"), CASES, ids=[f"{c[0]}-{c[1]}" for c in CASES])
def test_a_violated_requirement_fails_the_check_with_its_witness(prop: str, path: str, text: str) -> None:
    result = check(text, prop)
    assert result.semantics == path
    assert result.exit_code == 1, result.budget_message
    [v] = [v for v in result.violations if v.requirement == prop]
    if v.witness is not None and path == "pt" and prop != "bounded":
        net = result.net
        reached = fire_sequence(net, net.initial_marking, v.witness.sequence)
        assert net.marking_dict(reached) == dict(v.witness.marking)


@pytest.mark.parametrize("prop", REQUIREMENTS)
@pytest.mark.parametrize("path", ["pt", "sampled"])
def test_a_requirement_that_holds_passes(prop: str, path: str) -> None:
    result = check(GOOD[0 if path == "pt" else 1], prop)
    assert result.semantics == path, result.violations
    assert result.exit_code == 0, result.violations
    assert prop in result.required


@pytest.mark.parametrize("prop", REQUIREMENTS)
def test_a_requirement_not_asked_for_is_not_enforced(prop: str) -> None:
    text = VIOLATING[prop][0]
    others = [p for p in REQUIREMENTS if p != prop and VIOLATING[p][0] != text]
    result = check(text, others[0] if prop != "bounded" else "quasi-live")
    assert not [v for v in result.violations if v.requirement == prop]


def test_boundedness_of_a_net_with_signals_is_never_a_silent_pass() -> None:
    # each sample with C fires t once (b -> a, p) and each without fires u: p grows without bound. The
    # sampled path decides boundedness only by exhausting the state space, so the budget runs out: exit 3
    text = "net u signal C: bool place a = 1, b, p trans t: a -> b, p when C trans u: b -> a when not C end"
    result = check(text, "bounded")
    assert result.semantics == "sampled"
    assert result.exit_code == 3
    assert result.bounded is None
    assert result.budget_message


def test_unknown_requirements_are_bad_input() -> None:
    with pytest.raises(InputError, match="unknown property 'lively'"):
        parse_require("lively")
    with pytest.raises(InputError, match="unknown required properties"):
        CheckOptions(require=frozenset({"fast"}))


def test_a_sampled_check_out_of_time_spends_no_more_on_semiflows() -> None:
    """The check's time budget bounds all of it: once the sampled exploration has used it up, the
    P- and T-semiflows are not computed (each would have had up to its own second)."""
    from petrigrasp.dsl import load_grasp
    from tests.paths import NETS

    net, _ = load_grasp(NETS / "grasp.pn", 2)
    r = run_check(net, CheckOptions(time_budget_s=1e-6))
    assert r.budget_message is not None
    assert "time budget" in r.budget_message
    assert r.semiflows is not None
    assert r.semiflows.p is None
    assert r.semiflows.t is None
    assert r.semiflows.note is not None
    assert r.semiflows.note.count("no time left") == 2
