"""The reachability graph of a net without guards, explored breadth-first with whole-level array operations.

Why this shape: a plain Python BFS over tuples spends its time creating one object per state and per
edge. Here a BFS level is a handful of numpy passes over the frontier's markings as columns (places x
states); a marking is a mixed-radix key in 63-bit words, so a successor's key is its source's plus a
per-transition constant; a level's successors are deduplicated by one sort and looked up, sorted, in
the visited set; memory is written once, into buffers that grow in place. Narrow levels, where numpy's
per-call cost would rule, run in plain Python instead, and every path builds the same graph, id for id.

The modules, each with one job, from the bottom up (each imports only modules listed before it):

- ``keys``: the mixed-radix key layout, its encoding and decoding, key deltas, a level's deduplication;
- ``memory``: buffers that grow in place (``mremap``), glibc allocator tuning, ``trim_heap``;
- ``visited``: the two visited sets (sorted arrays for one-word keys, a hash table for wider ones);
- ``arcs``: the net's transitions compiled for whole-frontier enabling tests, priorities, overflow;
- ``space``: ``StateSpace``, the result (state ids in BFS order, CSR edges, markings decoded on demand);
- ``explorer``: ``explore`` and the level loop with its three paths (array, blocked, scalar levels),
  ``UnboundedNet``.

Exploration stops with ``BudgetExceeded`` (exit code 3) beyond ``max_states`` or ``time_budget_s``.
"""

from __future__ import annotations

from petrigrasp.analysis.statespace.explorer import DEFAULT_MAX_STATES, UnboundedNet, explore
from petrigrasp.analysis.statespace.memory import trim_heap, tune_allocator
from petrigrasp.analysis.statespace.space import NETWORKX_LIMIT, StateSpace

__all__ = [
    "DEFAULT_MAX_STATES",
    "NETWORKX_LIMIT",
    "StateSpace",
    "UnboundedNet",
    "explore",
    "trim_heap",
    "tune_allocator",
]
