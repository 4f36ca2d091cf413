"""The checks of a coordination net: a net with its trajectory-modification rules (a ``rules`` block).

They plug into ``analysis.check.run_check`` as a ``CheckExtension`` over the sampled state space, so a
coordination net gets the general findings (terminal markings outside the declared final ones, which
are always required here, and livelocks inside a sample) and these:

- ``phases``: every joint is in exactly one phase place (the families the rules give rules for) in
  every reachable state;
- ``final``: a final marking (the net's ``final`` predicate) is reachable, and reachable from every
  reachable state: no environment behaviour leaves the grasp stuck;
- ``feedback``: the paper's "phase 3 not reached" outcome is reachable and reported: the place ``failed``
  (the feedback to the superior level) is marked in some reachable state;
- ``markers``: every event marker a phase's rule reads (``marker_requirements``) is defined on every
  path that reaches the phase. Each event marker is a sticky observer bit of the exploration (its
  condition from ``marker_events``, evaluated after the step like the coordinator does), so a reachable
  state with a joint in the phase and the bit unset is a path on which the marker is undefined. Plan
  markers (k_PC, k_PDE, k_EQ) come from the planned trajectory known in advance; the coordinator
  refuses a plan that lacks them, so they are not the net's to check.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from petrigrasp.analysis.check import CheckExtension, run_check
from petrigrasp.analysis.result import CheckOptions, CheckResult, ExtensionReport, Finding, Violation, Witness
from petrigrasp.analysis.sampled import SampledSpace, backward_closure
from petrigrasp.model import Expr, Net, Scope
from petrigrasp.model.rules import Rules, marker_events, marker_requirements

FEEDBACK_PLACE = "failed"


def monitors(net: Net, rules: Rules) -> dict[str, Expr]:
    """The event markers' conditions as observer bits (``k_RC[thumb]``, ``k_SP3``)."""
    out: dict[str, Expr] = {}
    for name, event in marker_events(rules, net.joints).items():
        for inst, cond in event.conditions.items():
            if cond is not None:
                out[name if inst is None else f"{name}[{inst}]"] = cond
    return out


@dataclass(frozen=True)
class CoordinationChecks:
    """The checks above for ``net`` and its ``rules``, as a ``CheckExtension``."""

    net: Net
    rules: Rules
    name: str = "coordination"
    implies: frozenset[str] = frozenset({"deadlock-free"})  # a stuck controller is never acceptable

    def monitors(self) -> dict[str, Expr]:
        return monitors(self.net, self.rules)

    def check(
        self, space: SampledSpace, terminal: Sequence[int], witness: Callable[[int], Witness]
    ) -> tuple[ExtensionReport, list[Violation]]:
        net, rules = self.net, self.rules
        joints = net.joints
        families = [p.family for p in rules.phases]
        cell = {(f, j): net.place_index[f"{f}[{j}]"] for f in families for j in joints}
        violations: list[Violation] = []

        bad_phase = next(
            (
                s
                for s, m in enumerate(space.markings)
                if any(sum(m[cell[(f, j)]] for f in families) != 1 for j in joints)
            ),
            None,
        )
        if bad_phase is not None:
            violations.append(
                Violation("phases", "a joint is not in exactly one phase place", witness(bad_phase))
            )

        # the final phase: reachable at all, and from every reachable state
        final = net.final
        is_final = [
            final is not None
            and bool(final.evaluate(Scope({}, dict(zip((p.name for p in net.places), m, strict=True)))))
            for m in space.markings
        ]
        can = backward_closure(space, (i for i, f in enumerate(is_final) if f))
        stuck = next((i for i in range(space.n_states) if i not in can), None)
        if final is None:
            violations.append(Violation("final", "the net declares no final markings ('final ...')"))
        elif not any(is_final):
            violations.append(
                Violation("final", f"no reachable marking satisfies the final predicate {final}")
            )
        elif stuck is not None:
            violations.append(
                Violation(
                    "final",
                    f"from the witness no environment behaviour reaches the final predicate {final}",
                    witness(stuck),
                )
            )
        bad_terminal = [s for s in terminal if not is_final[s]]

        # the paper's feedback "phase 3 not reached" to the superior level
        fb = net.place_index.get(FEEDBACK_PLACE)
        hit = None if fb is None else next((s for s, m in enumerate(space.markings) if m[fb] > 0), None)
        if fb is None:
            violations.append(
                Violation(
                    "feedback",
                    f"the net has no place '{FEEDBACK_PLACE}', so the "
                    "outcome 'phase 3 not reached' cannot be reported to the superior "
                    "level",
                )
            )
        elif hit is None:
            violations.append(
                Violation(
                    "feedback",
                    f"'{FEEDBACK_PLACE}' is never marked: the outcome 'phase 3 not reached' is not reachable",
                )
            )

        marker_violations = self._markers(space, cell, families, witness)
        violations += marker_violations
        findings = (
            Finding("one_phase_per_joint", "every joint in exactly one phase", bad_phase is None),
            Finding("final_reachable", "final phase reachable", any(is_final)),
            Finding(
                "final_always_reachable",
                "final phase reachable from every state",
                any(is_final) and stuck is None,
            ),
            Finding("only_final_terminal", "only declared final markings are terminal", not bad_terminal),
            Finding(
                "markers_defined",
                "every marker a phase reads is defined on every path to it",
                not marker_violations,
            ),
            Finding(
                "phase3_not_reached",
                "'phase 3 not reached' is reported to the superior level",
                hit is not None,
                None if hit is None else witness(hit),
            ),
        )
        report = ExtensionReport(
            self.name,
            f"coordination checks (rules {rules.name})",
            {"rules": rules.name, "phases": tuple(families)},
            findings,
        )
        return report, violations

    def _markers(
        self,
        space: SampledSpace,
        cell: dict[tuple[str, str], int],
        families: list[str],
        witness: Callable[[int], Witness],
    ) -> list[Violation]:
        """Every marker a phase reads is defined on every path to the phase (one violation per phase and
        marker, with the first joint found)."""
        net, rules = self.net, self.rules
        needs = marker_requirements(rules)
        events = marker_events(rules, net.joints)
        mem_index = {name: i for i, name in enumerate(space.remembered)}
        out = []
        for family in families:
            for marker in sorted(needs.get(family, ())):
                if marker not in events:
                    continue  # a plan marker
                event = events[marker]
                for j in net.joints:
                    bit = marker if event.scope != "joint" else f"{marker}[{j}]"
                    if bit not in mem_index:  # a condition the net cannot decide (it reads the plan or time)
                        out.append(
                            Violation(
                                "markers",
                                f"phase '{family}' reads marker '{marker}', whose "
                                "condition cannot be decided from the net",
                            )
                        )
                        break
                    state = next(
                        (
                            s
                            for s, m in enumerate(space.markings)
                            if m[cell[(family, j)]] > 0 and not space.memory[s][mem_index[bit]]
                        ),
                        None,
                    )
                    if state is not None:
                        out.append(
                            Violation(
                                "markers",
                                f"phase '{family}' reads marker '{marker}', which is "
                                f"not defined on this path to a marking with '{family}[{j}]'",
                                witness(state),
                            )
                        )
                        break
        return out


def check_coordination(net: Net, rules: Rules | None, options: CheckOptions | None = None) -> CheckResult:
    """``petrigrasp check`` of a coordination net: with ``rules`` the coordination checks, else the plain
    check of the net."""
    extensions: list[CheckExtension] = [] if rules is None else [CoordinationChecks(net, rules)]
    return run_check(net, options, extensions)


_CHECKED: dict[tuple[Net, Rules], CheckResult] = {}


def checked(net: Net, rules: Rules) -> CheckResult:
    """``check_coordination`` with the default options, once per content of net and rules.

    Nets and rules are values: a copy with the same names but other arcs or rules is checked anew. The
    verdict is kept in the process and, across processes (sweep workers, the next command), in the
    user's cache directory under a digest of the net, the rules and the analysis code, so a check of
    the fifteen-joint net is paid once, not by every run.
    """
    key = (net, rules)
    if key not in _CHECKED:
        path = _cache_path(net, rules)
        result = _read_cached(path) if path is not None else None
        if result is None:
            result = check_coordination(net, rules)
            if path is not None:
                _write_cached(path, result)
        _CHECKED[key] = result
    return _CHECKED[key]


def content_digest(*values: object) -> str:
    """A digest of frozen model values by what they compare on (source spans and texts excluded)."""
    import dataclasses
    import hashlib

    def canon(v: object) -> object:
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            compared = (getattr(v, f.name) for f in dataclasses.fields(v) if f.compare)
            return (type(v).__name__, *map(canon, compared))
        if isinstance(v, tuple | list):
            return tuple(canon(x) for x in v)
        if isinstance(v, frozenset | set):
            return tuple(sorted(repr(canon(x)) for x in v))
        if isinstance(v, dict):
            return tuple(sorted((repr(k), repr(canon(x))) for k, x in v.items()))
        return repr(v)

    return hashlib.sha256(repr(tuple(canon(v) for v in values)).encode()).hexdigest()


_CODE = ("model", "analysis", "grasp/checks.py")  # the code a verdict comes from


def _cache_path(net: Net, rules: Rules) -> str | None:
    import os

    from petrigrasp.cachedir import code_digest, user_cache_dir

    base = user_cache_dir("checks")
    if base is None:
        return None
    return os.path.join(base, f"{code_digest(*_CODE)}-{content_digest(net, rules)}.pickle")


def _read_cached(path: str) -> CheckResult | None:
    from petrigrasp.cachedir import read_pickle

    result: CheckResult | None = read_pickle(path, CheckResult)
    return result


def _write_cached(path: str, result: CheckResult) -> None:
    from dataclasses import replace

    from petrigrasp.cachedir import write_pickle

    write_pickle(path, replace(result, space=None))
