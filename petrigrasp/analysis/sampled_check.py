"""``check`` for nets with signals: the sampled semantics, and for coordination nets the grasp checks.

A coordination net is a net with its trajectory-modification rules (a ``rules`` block). Besides the
general findings (terminal markings outside the declared final ones, livelocks inside a sample), its
checks are those of DESIGN section 5 and issue 4:

- ``phases``: every joint is in exactly one phase place (the families the rules give rules for) in
  every reachable state;
- ``final``: a final marking (the net's ``final`` predicate) is reachable, and reachable from every
  reachable state: no environment behaviour leaves the grasp stuck;
- ``terminal``: the only terminal markings are declared final ones;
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

import time

from petrigrasp.analysis.check import CheckOptions, CheckResult, Violation
from petrigrasp.analysis.sampled import (
    SampledSpace,
    analyse_sampled,
    backward_closure,
    explore_sampled,
    replay,
)
from petrigrasp.errors import BudgetExceeded
from petrigrasp.model import Expr, Marking, Net, Scope
from petrigrasp.model.rules import Rules, marker_events, marker_requirements

FEEDBACK_PLACE = "failed"


def _describe(samples: tuple) -> tuple[str, ...]:
    out = []
    for s in samples:
        on = sorted(n for n, v in s.signals.items() if v is True)
        other = sorted(f"{n}={v}" for n, v in s.signals.items() if not isinstance(v, bool))
        fired = " ".join(s.fired) if s.fired else "nothing fires"
        out.append(f"signals {{{', '.join(on + other)}}}: {fired}")
    return tuple(out)


def _witness(space: SampledSpace, state: int) -> tuple[dict[str, int], tuple[str, ...]]:
    samples, concrete = replay(space, state)
    return space.net.marking_dict(Marking(concrete)), _describe(samples)


def _witness_dict(space: SampledSpace, state: int) -> dict[str, object]:
    marking, seq = _witness(space, state)
    return {"marking": marking, "sequence": list(seq)}


def _places_scope(net: Net, marking: tuple[int, ...]) -> Scope:
    return Scope({}, {p.name: c for p, c in zip(net.places, marking, strict=True)})


def _monitors(net: Net, rules: Rules) -> dict[str, Expr]:
    out: dict[str, Expr] = {}
    for name, event in marker_events(rules, net.joints).items():
        for inst, cond in event.conditions.items():
            if cond is not None:
                out[name if inst is None else f"{name}[{inst}]"] = cond
    return out


def _grasp_checks(net: Net, rules: Rules, space: SampledSpace, terminal: list[int]) -> tuple[
        list[Violation], dict[str, object], list[str]]:
    joints = net.joints
    families = [p.family for p in rules.phases]
    cell = {(f, j): net.place_index[f"{f}[{j}]"] for f in families for j in joints}
    violations: list[Violation] = []
    facts: dict[str, object] = {"phases": [f for f in families]}
    lines: list[str] = []

    bad_phase = next((s for s, m in enumerate(space.markings)
                      if any(sum(m[cell[(f, j)]] for f in families) != 1 for j in joints)), None)
    facts["one_phase_per_joint"] = bad_phase is None
    if bad_phase is not None:
        marking, seq = _witness(space, bad_phase)
        violations.append(Violation("phases", "a joint is not in exactly one phase place", marking, seq))

    # the final phase: reachable at all, and from every reachable state
    final = net.final
    is_final = [final is not None and bool(final.evaluate(_places_scope(net, m))) for m in space.markings]
    facts["final_reachable"] = any(is_final)
    can = backward_closure(space, (i for i, f in enumerate(is_final) if f))
    stuck = next((i for i in range(space.n_states) if i not in can), None)
    facts["final_always_reachable"] = stuck is None
    if final is None:
        violations.append(Violation("final", "the net declares no final markings ('final ...')"))
    elif not any(is_final):
        violations.append(Violation("final", f"no reachable marking satisfies the final predicate {final}"))
    elif stuck is not None:
        marking, seq = _witness(space, stuck)
        violations.append(Violation("final", f"from the witness no environment behaviour reaches the final "
                                    f"predicate {final}", marking, seq))

    bad_terminal = [s for s in terminal if not is_final[s]]
    facts["only_final_terminal"] = not bad_terminal
    if bad_terminal:
        marking, seq = _witness(space, bad_terminal[0])
        violations.append(Violation("terminal", f"{len(bad_terminal)} terminal states are not declared final",
                                    marking, seq))

    # the paper's feedback "phase 3 not reached" to the superior level
    fb = net.place_index.get(FEEDBACK_PLACE)
    hit = None if fb is None else next((s for s, m in enumerate(space.markings) if m[fb] > 0), None)
    if fb is None:
        violations.append(Violation("feedback", f"the net has no place '{FEEDBACK_PLACE}', so the outcome "
                                    "'phase 3 not reached' cannot be reported to the superior level"))
        facts["phase3_not_reached"] = None
    elif hit is None:
        violations.append(Violation("feedback", f"'{FEEDBACK_PLACE}' is never marked: the outcome 'phase 3 "
                                    "not reached' is not reachable"))
        facts["phase3_not_reached"] = None
    else:
        marking, seq = _witness(space, hit)
        facts["phase3_not_reached"] = {"marking": marking, "sequence": list(seq)}
        lines.append(f"'phase 3 not reached' is reported to the superior level after {len(seq)} samples: "
                     + "; ".join(seq[-3:]))

    # every marker a phase reads is defined on every path to the phase
    needs = marker_requirements(rules)
    events = marker_events(rules, joints)
    mem_index = {name: i for i, name in enumerate(space.remembered)}
    marker_findings = []
    for family in families:
        for marker in sorted(needs.get(family, ())):
            if marker not in events:
                continue  # a plan marker
            event = events[marker]
            for j in joints:
                inst = j if event.scope == "joint" else None
                bit = marker if inst is None else f"{marker}[{inst}]"
                if bit not in mem_index:  # a condition the net cannot decide (it reads the plan or time)
                    marker_findings.append((family, marker, j, None))
                    break
                state = next((s for s, m in enumerate(space.markings)
                              if m[cell[(family, j)]] > 0 and not space.memory[s][mem_index[bit]]), None)
                if state is not None:
                    marker_findings.append((family, marker, j, state))
                    break
    facts["markers_defined"] = not marker_findings
    yes = {True: "yes", False: "NO"}
    lines[:0] = [
        f"every joint in exactly one phase: {yes[facts['one_phase_per_joint']]}",
        f"final phase reachable from every state: {yes[stuck is None and any(is_final)]}",
        f"only declared final markings are terminal: {yes[facts['only_final_terminal']]}",
        f"every marker a phase reads is defined on every path to it: {yes[not marker_findings]}",
    ]
    for family, marker, j, state in marker_findings:
        if state is None:
            violations.append(Violation("markers", f"phase '{family}' reads marker '{marker}', whose "
                                        "condition cannot be decided from the net"))
            continue
        marking, seq = _witness(space, state)
        violations.append(Violation("markers", f"phase '{family}' reads marker '{marker}', which is not "
                                    f"defined on this path to a marking with '{family}[{j}]'", marking, seq))
    return violations, facts, lines


def run_sampled_check(net: Net, options: CheckOptions, started: float,
                      rules: Rules | None = None) -> CheckResult:
    monitors = _monitors(net, rules) if rules is not None else None
    try:
        space = explore_sampled(net, max_states=options.max_states, time_budget_s=options.time_budget_s,
                                monitors=monitors)
    except BudgetExceeded as exc:
        return CheckResult(net, options, time.perf_counter() - started, budget_message=exc.message)
    props = analyse_sampled(space)
    violations: list[Violation] = []
    for lock in props.livelocks[:1]:
        violations.append(Violation("livelock", lock.message, lock.marking, _describe(lock.samples)))
    terminal_ids = list(props.terminal_states)
    unexpected = [s for s in terminal_ids if net.final is None
                  or not net.final.evaluate(_places_scope(net, space.markings[s]))]
    if "deadlock-free" in options.require and unexpected and rules is None:
        marking, seq = _witness(space, unexpected[0])
        violations.append(Violation("deadlock-free", f"{len(unexpected)} terminal states outside the "
                                    "declared final ones: the controller is stuck whatever the environment "
                                    "does",
                                    marking, seq))
    if "safe" in options.require and not props.one_safe and props.unsafe_witness is not None:
        violations.append(Violation("safe", "a reachable marking puts more than one token in a place",
                                    props.unsafe_witness.marking, _describe(props.unsafe_witness.samples)))
    extra: dict[str, object] = {
        "semantics": "sampled",
        "symmetry": space.symmetric,
        "joints": list(net.joints),
        "state_space": {"states": props.states, "edges": props.edges,
                        "max_tokens_place": props.max_tokens_place,
                        "max_tokens_marking": props.max_tokens_marking},
        "bounded": True, "unbounded_places": [],
        "terminal_markings": [{"marking": w.marking, "sequence": list(_describe(w.samples))}
                              for w in props.terminal_markings],
        "deadlock": {"found": bool(unexpected),
                     "dead_markings": len({space.markings[s] for s in terminal_ids}),
                     "unexpected": len({space.markings[s] for s in unexpected}),
                     "witness": _witness_dict(space, unexpected[0]) if unexpected else None},
        "quasi_live": props.quasi_live, "dead_transitions": list(props.dead_transitions),
        "live": props.live, "one_safe": props.one_safe, "place_bounds": props.place_bounds,
        "livelocks": len(props.livelocks),
    }
    lines = [f"sampled semantics: {props.states:,} states, {props.edges:,} edges"
             + (f" up to joint symmetry ({len(net.joints)} joints)" if space.symmetric else "")]
    lines += [f"terminal marking: {net.format_marking(net.marking(w.marking))}"
              for w in props.terminal_markings[:4]]
    if rules is not None:
        grasp_violations, facts, grasp_lines = _grasp_checks(net, rules, space, terminal_ids)
        violations += grasp_violations
        extra["coordination"] = {"rules": rules.name, **facts}
        lines += grasp_lines
    return CheckResult(net, options, time.perf_counter() - started, p_semiflows=None, t_semiflows=None,
                       violations=tuple(violations), extra=extra, report_lines=tuple(lines))

