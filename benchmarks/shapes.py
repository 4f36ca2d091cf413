"""Generated nets for the state-space benchmark: the shapes that stress an explorer in other ways than the
contest nets of ``tests/data/mcc`` do.

- ``chain``: 50,000 tokens moved one at a time from one place to another: 50,001 states, each BFS level
  holds exactly one state (a deep, narrow state space: per-level costs dominate). ``Chain-1000000`` is
  the same with a million tokens: at 50,001 states the process start (Python, numpy) is most of either
  tool's time, at a million the search is.
- ``peterson``: the generalised Peterson mutual exclusion of the contest's ``Peterson`` model for 3
  processes (``Peterson-PT-2``): its place families (idle, want, ask, test-turn, turn, and the
  begin-loop / test-identity / test-alone / is-end-loop places of the inner loop) give its 102 places;
  the transitions are written from the algorithm (120; the contest's PNML has 126), so the state space
  is of the same kind and size but not the contest's (18,300 states, the contest lists 20,754).
  Thousands of minimal T-semiflows: semiflows, not the exploration, are what costs.
- ``token_ring``: Dijkstra's self-stabilising token ring of the contest's ``TokenRing-PT-010``: 11
  machines with 11 values each (121 places), 1,111 transitions, started in the illegitimate marking
  where machine i holds value i: 58,905 states, the contest's count.
- ``mapk``: the MAPK signalling cascade of the contest's ``MAPK`` model (Levchenko et al. 2000 as
  Heiner, Gilbert and Donaldson write it as a Petri net: 22 places, 30 transitions, ten enzymatic
  reactions ``S + E <-> SE -> P + E``). The contest's initial marking for ``MAPK-PT-008`` was not
  available here; Raf 6, MEK 8, ERK 8 and one each of RasGTP and the three phosphatases give a cascade
  of the same size and shape (6,647,074 states and 79,099,350 firings against the contest's 6,110,643
  and 78,948,888).

Each generator returns a ``petrigrasp`` net; ``write(name, directory)`` writes it as PNML so that every
tool reads the same file. ``EXPECTED`` holds the counts that the generated nets must give, each from a
source independent of ``petrigrasp``'s explorer: the chain's by hand, the token ring's states from the
contest, the rest from ``peers/plain_bfs.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from petrigrasp.model.net import Net

CHAIN_TOKENS = 50_000
PETERSON_PROCESSES = 3
RING_MACHINES = 11
MAPK_MARKING = {"Raf": 6, "RasGTP": 1, "Phase1": 1, "MEK": 8, "Phase2": 1, "ERK": 8, "Phase3": 1}


def chain(tokens: int = CHAIN_TOKENS) -> Net:
    """``tokens`` tokens moved one at a time from ``a`` to ``b``: tokens + 1 states in a line."""
    return Net.build(
        f"Chain-{tokens}", [("a", tokens), "b"], [{"name": "move", "inputs": {"a": 1}, "outputs": {"b": 1}}]
    )


def _arcs(names: list[str]) -> dict[str, int]:
    out: dict[str, int] = {}
    for n in names:
        out[n] = out.get(n, 0) + 1
    return out


def peterson(processes: int = PETERSON_PROCESSES) -> Net:
    """Generalised Peterson (filter) mutual exclusion: ``processes - 1`` tours, each setting the turn of
    the tour and then scanning every other process for a raised flag."""
    procs, tours = range(processes), range(processes - 1)
    places: list[tuple[str, int] | str] = []
    for i in procs:
        places += [(f"Idle_{i}", 1), (f"Want_{i}_F", 1), f"Want_{i}_T", f"CS_{i}"]
        for j in tours:
            places += [f"Ask_{i}_{j}", f"TestTurn_{i}_{j}"]
            for k in procs:
                places += [f"{kind}_{i}_{j}_{k}" for kind in ("Begin", "Ident", "Alone", "End")]
    for j in tours:
        places += [(f"Turn_{j}_{k}", 1 if k == 0 else 0) for k in procs]
    trans: list[dict[str, object]] = []

    def t(name: str, ins: list[str], outs: list[str]) -> None:
        trans.append({"name": name, "inputs": _arcs(ins), "outputs": _arcs(outs)})

    for i in procs:
        t(f"ask_{i}", [f"Idle_{i}", f"Want_{i}_F"], [f"Ask_{i}_0", f"Want_{i}_T"])
        for j in tours:
            after = f"Ask_{i}_{j + 1}" if j + 1 < len(tours) else f"CS_{i}"
            for k in procs:
                turn = f"Turn_{j}_{k}"
                t(f"setturn_{i}_{j}_{k}", [f"Ask_{i}_{j}", turn], [f"TestTurn_{i}_{j}", f"Turn_{j}_{i}"])
                if k != i:  # the turn went to another process: this tour is passed
                    t(f"turndiff_{i}_{j}_{k}", [f"TestTurn_{i}_{j}", turn], [after, turn])
            mine = f"Turn_{j}_{i}"
            t(f"turnequal_{i}_{j}", [f"TestTurn_{i}_{j}", mine], [f"Begin_{i}_{j}_0", mine])
            for k in procs:
                t(f"begin_{i}_{j}_{k}", [f"Begin_{i}_{j}_{k}"], [f"Ident_{i}_{j}_{k}"])
                if k == i:
                    t(f"self_{i}_{j}", [f"Ident_{i}_{j}_{k}"], [f"End_{i}_{j}_{k}"])
                else:
                    t(f"other_{i}_{j}_{k}", [f"Ident_{i}_{j}_{k}"], [f"Alone_{i}_{j}_{k}"])
                    t(
                        f"alone_{i}_{j}_{k}",
                        [f"Alone_{i}_{j}_{k}", f"Want_{k}_F"],
                        [f"End_{i}_{j}_{k}", f"Want_{k}_F"],
                    )
                    t(
                        f"notalone_{i}_{j}_{k}",
                        [f"Alone_{i}_{j}_{k}", f"Want_{k}_T"],
                        [f"TestTurn_{i}_{j}", f"Want_{k}_T"],
                    )
                if k + 1 < processes:
                    t(f"next_{i}_{j}_{k}", [f"End_{i}_{j}_{k}"], [f"Begin_{i}_{j}_{k + 1}"])
                else:
                    t(f"endloop_{i}_{j}", [f"End_{i}_{j}_{k}"], [after])
        t(f"leave_{i}", [f"CS_{i}", f"Want_{i}_T"], [f"Idle_{i}", f"Want_{i}_F"])
    return Net.build(f"PetersonLike-{processes}", places, trans)


def token_ring(machines: int = RING_MACHINES) -> Net:
    """Dijkstra's K-state token ring, K = machines: machine 0 is privileged when its value equals the
    last machine's (and increments it), machine i > 0 when its value differs from machine i - 1's
    (and copies it). Place ``S_i_v``: machine i holds value v; machine i starts with value i."""
    k = machines
    places: list[tuple[str, int]] = [(f"S_{i}_{v}", 1 if v == i else 0) for i in range(k) for v in range(k)]
    trans: list[dict[str, object]] = []
    for v in range(k):
        trans.append(
            {
                "name": f"m0_{v}",
                "inputs": {f"S_0_{v}": 1, f"S_{k - 1}_{v}": 1},
                "outputs": {f"S_0_{(v + 1) % k}": 1, f"S_{k - 1}_{v}": 1},
            }
        )
    for i in range(1, k):
        for a in range(k):
            for b in range(k):
                if a != b:
                    trans.append(
                        {
                            "name": f"m{i}_{a}_{b}",
                            "inputs": {f"S_{i - 1}_{a}": 1, f"S_{i}_{b}": 1},
                            "outputs": {f"S_{i - 1}_{a}": 1, f"S_{i}_{a}": 1},
                        }
                    )
    return Net.build(f"TokenRing-{k}", places, trans)


def mapk(marking: dict[str, int] | None = None) -> Net:
    """The three-stage MAPK cascade: Raf by RasGTP, MEK twice by RafP, ERK twice by MEKPP, each
    phosphorylation undone by its phosphatase; every step ``S + E <-> SE -> P + E``."""
    m = MAPK_MARKING if marking is None else marking
    names = [
        "Raf",
        "RasGTP",
        "Raf_RasGTP",
        "RafP",
        "Phase1",
        "RafP_Phase1",
        "MEK",
        "MEK_RafP",
        "MEKP",
        "MEKP_RafP",
        "MEKPP",
        "Phase2",
        "MEKPP_Phase2",
        "MEKP_Phase2",
        "ERK",
        "ERK_MEKPP",
        "ERKP",
        "ERKP_MEKPP",
        "ERKPP",
        "Phase3",
        "ERKPP_Phase3",
        "ERKP_Phase3",
    ]
    trans: list[dict[str, object]] = []

    def enzyme(s: str, e: str, c: str, product: str) -> None:
        n = len(trans)
        trans.append({"name": f"r{n + 1}", "inputs": {s: 1, e: 1}, "outputs": {c: 1}})
        trans.append({"name": f"r{n + 2}", "inputs": {c: 1}, "outputs": {s: 1, e: 1}})
        trans.append({"name": f"r{n + 3}", "inputs": {c: 1}, "outputs": {product: 1, e: 1}})

    enzyme("Raf", "RasGTP", "Raf_RasGTP", "RafP")
    enzyme("RafP", "Phase1", "RafP_Phase1", "Raf")
    enzyme("MEK", "RafP", "MEK_RafP", "MEKP")
    enzyme("MEKP", "RafP", "MEKP_RafP", "MEKPP")
    enzyme("MEKPP", "Phase2", "MEKPP_Phase2", "MEKP")
    enzyme("MEKP", "Phase2", "MEKP_Phase2", "MEK")
    enzyme("ERK", "MEKPP", "ERK_MEKPP", "ERKP")
    enzyme("ERKP", "MEKPP", "ERKP_MEKPP", "ERKPP")
    enzyme("ERKPP", "Phase3", "ERKPP_Phase3", "ERKP")
    enzyme("ERKP", "Phase3", "ERKP_Phase3", "ERK")
    return Net.build("MAPK-like", [(n, m.get(n, 0)) for n in names], trans)


LONG_CHAIN_TOKENS = 1_000_000  # where the search, not the process start, is what is timed

GENERATORS: dict[str, Callable[[], Net]] = {
    "Chain-50000": chain,
    "Chain-1000000": lambda: chain(LONG_CHAIN_TOKENS),
    "PetersonLike-3": peterson,
    "TokenRing-11": token_ring,
    "MAPK-like": mapk,
}

# (states, edges) each net must give; see the module doc for where each number comes from
EXPECTED: dict[str, tuple[int, int]] = {
    "Chain-50000": (CHAIN_TOKENS + 1, CHAIN_TOKENS),
    "Chain-1000000": (LONG_CHAIN_TOKENS + 1, LONG_CHAIN_TOKENS),
    "PetersonLike-3": (18_300, 54_900),
    "TokenRing-11": (58_905, 294_050),
    "MAPK-like": (6_647_074, 79_099_350),
}


def write(name: str, directory: Path) -> Path:
    """Write the generated net ``name`` as PNML into ``directory``; its path."""
    from petrigrasp.io.pnml import write_pnml

    path = directory / f"{name}.pnml"
    write_pnml(GENERATORS[name](), path)
    return path
