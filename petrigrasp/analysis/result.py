"""What ``check`` answers, as typed immutable data; ``petrigrasp.report`` turns it into text, Markdown,
JSON or DOT.

Both analysis paths fill the same ``CheckResult``: the P/T path from the reachability graph (one edge
per firing), the sampled path of nets with signals from the sampled state space (one edge per controller
sample). A field is None where its question was not answered (a budget ran out, or the question does not
apply to that path). Witnesses name transitions on the P/T path and samples on the sampled path.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from petrigrasp.errors import EXIT_BUDGET, EXIT_OK, EXIT_VIOLATED, InputError, did_you_mean

if TYPE_CHECKING:  # pragma: no cover - annotations only
    from petrigrasp.analysis.sampled import SampledSpace
    from petrigrasp.analysis.statespace import StateSpace
    from petrigrasp.model.formula import Query
    from petrigrasp.model.net import Net

REQUIREMENTS = ("bounded", "deadlock-free", "live", "quasi-live", "safe", "reversible")
DEFAULT_REQUIRE = frozenset({"bounded", "deadlock-free"})
# the parts of a P/T check, as ``CheckOptions.phase`` names them when each begins
PHASES = ("P-semiflows", "exploration", "Karp-Miller coverability", "T-semiflows", "properties", "formulas")
# in the note of a formula the check's --time-budget left undecided (exit 3)
OUT_OF_TIME = "the check's time budget ran out"


def parse_require(text: str | None) -> frozenset[str]:
    """``--require`` text (comma-separated names of ``REQUIREMENTS``) to a set; None gives the default."""
    if text is None:
        return DEFAULT_REQUIRE
    names = frozenset(n.strip() for n in text.split(",") if n.strip())
    for n in sorted(names):
        if n not in REQUIREMENTS:
            raise InputError(
                f"--require: unknown property '{n}'; known: {', '.join(REQUIREMENTS)}",
                hint=did_you_mean(n, REQUIREMENTS),
            )
    return names


@dataclass(frozen=True)
class CheckOptions:
    """Budgets and requirements of one check.

    ``time_budget_s`` bounds the whole check (P-semiflows, exploration, Karp-Miller after a state
    budget, T-semiflows and every formula; the properties of an explored space are not cut).
    ``progress(states, depth)`` is called now and then during long explorations, ``phase(name)`` as each
    part of a P/T check begins (``PHASES``). ``semiflow_rows`` and ``semiflow_time_s`` cap each semiflow
    computation (P before the exploration, T after it with at most what is left of ``time_budget_s``
    and, on a P/T check, at most as long as the rest of the check took, 0.25 s at least); a computation
    they cut is reported as not computed, with how far it got.
    """

    max_states: int = 5_000_000
    time_budget_s: float | None = None
    require: frozenset[str] = DEFAULT_REQUIRE
    progress: Callable[[int, int], None] | None = field(default=None, compare=False)
    # ``formula_progress(done, total)`` after every formula answered over the explored space
    formula_progress: Callable[[int, int], None] | None = field(default=None, compare=False)
    phase: Callable[[str], None] | None = field(default=None, compare=False)
    semiflow_rows: int = 20_000
    semiflow_time_s: float | None = 1.0
    formulas: tuple[Query, ...] = ()  # answered besides the net's own properties (``--formulas``)

    def __post_init__(self) -> None:
        unknown = sorted(self.require - set(REQUIREMENTS))
        if unknown:
            raise InputError(
                f"unknown required properties {', '.join(unknown)}; known: {', '.join(REQUIREMENTS)}"
            )


@dataclass(frozen=True)
class Witness:
    """A reachable marking (place -> count, zeros omitted) and a shortest way there from the initial
    marking: transition names on the P/T path, one description per sample on the sampled path."""

    marking: Mapping[str, int]
    sequence: tuple[str, ...]


@dataclass(frozen=True)
class Violation:
    """A required property that does not hold, with a replayable witness where one exists."""

    requirement: str
    message: str
    witness: Witness | None = None


@dataclass(frozen=True)
class FormulaAnswer:
    """The answer to one formula (``id``: a property's name or a contest formula's id) in the initial
    state: True/False, an integer for a bound, None when it was not decided (``note`` says why).

    ``witness`` is a path from the initial marking that shows the answer: ``role`` "witness" (the formula
    holds) or "counterexample" (it fails). With ``loop`` the path is a lasso: the loop's sequence, fired
    from the witness's marking, returns to it and repeats forever. ``note`` adds what a reader should
    know (decided on the fly, the path ends in a dead marking, ...).
    """

    id: str
    formula: str
    value: bool | int | None
    witness: Witness | None = None
    loop: tuple[str, ...] | None = None
    role: str | None = None
    note: str | None = None


@dataclass(frozen=True)
class StateSpaceSummary:
    """The contest's StateSpace examination: edges count firings (P/T) or samples (nets with signals)."""

    states: int
    edges: int
    max_tokens_place: int
    max_tokens_marking: int


@dataclass(frozen=True)
class Deadlock:
    """Dead markings (P/T: nothing enabled; sampled: terminal, whatever the environment does).

    ``found`` means a dead marking outside the net's declared ``final`` ones exists, which for a net
    without ``final`` is the contest's ReachabilityDeadlock; ``witness`` leads to the nearest of those.
    """

    found: bool
    dead_markings: int
    unexpected: int
    witness: Witness | None = None


@dataclass(frozen=True)
class Pumping:
    """Why a net is unbounded (Karp-Miller): after ``prefix``, every repetition of ``repeat`` adds tokens
    to ``pumped``."""

    prefix: tuple[str, ...]
    repeat: tuple[str, ...]
    pumped: tuple[str, ...]


@dataclass(frozen=True)
class Semiflows:
    """Minimal P- and T-semiflows (place or transition -> coefficient); None where not computed, and why
    in ``note``."""

    p: tuple[Mapping[str, int], ...] | None
    t: tuple[Mapping[str, int], ...] | None
    note: str | None = None


@dataclass(frozen=True)
class SampledSummary:
    """What only the sampled path has: joint symmetry, the terminal markings, livelocks."""

    symmetric: bool
    joints: tuple[str, ...]
    terminal_markings: tuple[Witness, ...]
    livelocks: int


@dataclass(frozen=True)
class Finding:
    """One answer of a check extension: ``key`` names it in JSON, ``label`` in text; ``holds`` is the
    verdict (None: not decided) and ``witness`` a path that shows it, where one exists."""

    key: str
    label: str
    holds: bool | None
    witness: Witness | None = None


@dataclass(frozen=True)
class ExtensionReport:
    """The findings of a check extension (for instance the coordination checks of a grasp net)."""

    name: str
    title: str
    attributes: Mapping[str, str | tuple[str, ...]]
    findings: tuple[Finding, ...]


@dataclass(frozen=True, eq=False)
class CheckResult:
    """Every answer of one check; ``violations`` lists the required properties that fail."""

    net: Net
    options: CheckOptions
    elapsed_s: float
    semantics: str  # "pt" (one edge per firing) | "sampled" (one edge per controller sample)
    state_space: StateSpaceSummary | None = None
    bounded: bool | None = None
    unbounded_places: tuple[str, ...] = ()
    pumping: Pumping | None = None
    deadlock: Deadlock | None = None
    quasi_live: bool | None = None
    dead_transitions: tuple[str, ...] = ()
    live: bool | None = None
    non_live: Mapping[str, Witness | None] = field(default_factory=dict)
    one_safe: bool | None = None
    unsafe_witness: Witness | None = None
    stable_marking: bool | None = None
    stable_places: tuple[str, ...] = ()
    reversible: bool | None = None
    irreversible_witness: Witness | None = None
    home_state: bool | None = None
    place_bounds: Mapping[str, int | None] | None = None  # None: unbounded (omega)
    semiflows: Semiflows | None = None
    sampled: SampledSummary | None = None
    extensions: tuple[ExtensionReport, ...] = ()
    required: frozenset[str] = DEFAULT_REQUIRE  # what was enforced: the options' and the extensions'
    properties: tuple[FormulaAnswer, ...] = ()  # the net's ``property`` statements, required
    formulas: tuple[FormulaAnswer, ...] = ()  # the options' formulas, in file order
    violations: tuple[Violation, ...] = ()
    budget_message: str | None = None  # a budget ran out before an answer
    undecided: Mapping[str, str] = field(default_factory=dict)  # required property -> why it has no answer
    space: StateSpace | SampledSpace | None = field(default=None, repr=False)

    @property
    def exit_code(self) -> int:
        if self.violations:
            return EXIT_VIOLATED
        if self.budget_message is not None or self.undecided:
            return EXIT_BUDGET
        return EXIT_OK
