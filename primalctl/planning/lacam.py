"""LaCAM: a complete search over configurations, with the collision shield as its successor generator.

LaCAM (Okumura, "LaCAM: Search-Based Algorithm for Quick Multi-Agent Pathfinding", AAAI 2023) searches depth
first over joint configurations of the team. Each configuration (a high-level node) generates a successor with
PIBT: here the collision shield, with the policy's preferences seen from that configuration. PIBT alone is
incomplete (it can repeat configurations forever, e.g. when two agents must pass in a corridor with a side
pocket); LaCAM makes the search complete by giving each node a lazily grown tree of constraints ("the k-th agent
in priority order goes to cell v", grown breadth first over the agents in priority order and their preferred
cells). Each visit of a node generates its successor under its next constraint, so in the limit every successor of
every configuration is tried: a solution is found whenever one exists within the node budget and step limit. As in
LaCAM* (Okumura, IJCAI 2023), a configuration met again is put back on top of the search. The first solution found
is returned; ``refine`` then lowers its sum of costs by large neighbourhood search (``src/native/refine.cpp``:
MAPF-LNS, Li et al., IJCAI 2021, as Okumura's "Engineering LaCAM*", AAMAS 2024, refines LaCAM's first solutions:
groups of agents replanned by space-time A* around the others, kept only when cheaper). Veerapaneni et al.
(ICAPS 2024) plan with a learned policy in LaCAM in the same way ("full-horizon" planning).

With shortest-path preferences (``planning.shield.DistanceRanker``, ``eval --policy pibt``) and no progress rule
(``planning.rules``) the whole search runs in the native core (``src/native/lacam.cpp``), which draws the ranker's
tie-breaks from its generator's state as the Python loop does and so returns the same plans; ``LacamSearch`` stays
the reference, and searches with any other ranker (a network's) or rule run in it.

A ranking policy takes part through ``preferences(env, obs, info)`` and, when it has memory (a recurrent network),
``memory()`` / ``recall(memory)``: each node keeps the memory its policy had after seeing it, and its successors
start from there. Where a path's memories would outgrow ``MEMORY_BUDGET`` (a network's, for thousands of agents),
only every k-th node along it keeps its own, and ``remember`` recomputes the others' from there when the search needs
them again: the same plans in bounded memory. The search places the environment at each configuration to observe it
and leaves it at the start.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from primalctl import _native
from primalctl.core.env import MAPFEnv
from primalctl.planning.base import RankingPolicy
from primalctl.planning.rules import ProgressRule
from primalctl.planning.shield import DistanceRanker, PibtShield, constrained_actions, next_priority

# bytes of recurrent memory the configurations of one path of the longest allowed depth may keep: a network's
# memory (an LSTM state per agent) is 10 MB for 10,000 agents, and a search of 1,000 configurations would keep
# 10 GB; beyond the budget only every k-th configuration along a path keeps it, and the others' are recomputed
# from there when the search comes back to them (checkpointing, as reverse-mode differentiation of long computations
# keeps only some of their states: Griewank 1992)
MEMORY_BUDGET = 1 << 30
_DROPPED = object()  # a configuration's memory let go (``LacamSearch.memory_of``)


STEPS_PER_NODE = 10  # search steps allowed per configuration of the budget (most steps generate none)
LACAM_NODES = 2000  # configurations a search may generate unless its budget says otherwise (eval's --lacam-nodes)
LACAM_RESTART_NODES = 1000  # configurations of a search's first try before it restarts (``shielded.Searched.search``)


NODES_STEPS = 256  # with a growing budget, its nodes are per this many steps of the step limit (PRIMAL's least limit)


@dataclass(frozen=True)
class SearchBudget:
    """When a search without a plan stops: once it has generated ``nodes`` configurations (None: no bound; and at
    most ``STEPS_PER_NODE`` times as many search steps) or ``seconds`` of wall time after it started (None: no
    clock), whichever comes first. ``grows``: ``nodes`` per ``NODES_STEPS`` steps of the episode's step limit, never
    fewer than ``nodes`` (eval's default: a plan of a long-horizon world is as many configurations deep as it has
    steps, so a fixed budget would buy it fewer tries than a short one)."""

    nodes: int | None = LACAM_NODES
    seconds: float | None = None
    grows: bool = False

    def nodes_for(self, max_steps: int) -> int | None:
        """The configurations the budget allows an episode of ``max_steps`` steps."""
        if self.nodes is None or not self.grows:
            return self.nodes
        return max(self.nodes, self.nodes * max_steps // NODES_STEPS)

    def __post_init__(self) -> None:
        if self.nodes is None and self.seconds is None:
            raise ValueError("a LaCAM search needs a node budget, a time limit or both")


@dataclass(eq=False)
class _Node:
    cells: np.ndarray  # (N,) flat padded cells
    parent: _Node | None
    depth: int  # steps from the start along the parent links
    priority: np.ndarray
    prefs: np.ndarray  # (N, A) the policy's preferences seen from here
    memory: Any
    order: np.ndarray = field(init=False)
    tree: deque = field(default_factory=lambda: deque([()]))  # constraints not tried yet: ((agent, cell), ...)
    stuck: np.ndarray | None = None  # (N,) agents a progress rule found stuck here (``planning.rules.deadlock``)

    def __post_init__(self) -> None:
        self.order = np.argsort(-self.priority, kind="stable")


@dataclass(frozen=True)
class SearchResult:
    """What the search found: a plan (T+1, N) of flat padded cells from the start, solved or the best partial."""

    cells: np.ndarray
    solved: bool
    nodes: int  # configurations generated (each one policy evaluation)
    refined: tuple[int, int] | None = None  # sum of costs before and after ``refine`` (None: not refined)
    # no plan exists from the start under the collision model: the search generated every configuration reachable
    # from it (its stack ran dry, never cut by the step limit, the budget or the clock, and no progress rule steered it)
    exhausted: bool = False


class LacamSearch:
    """One LaCAM search from where ``env``'s agents stand (see the module): the Python loop, the reference of the
    native one and the one network rankers use; public so that benchmarks may time it or change a rule of it."""

    def __init__(self, env: MAPFEnv, ranker: RankingPolicy, shield: PibtShield, max_depth: int,
                 rules: Sequence[ProgressRule] = (), samples: int = 1) -> None:
        self.env, self.ranker, self.shield, self.max_depth = env, ranker, shield, max_depth
        self.samples = samples  # PIBT runs per successor, the cheapest kept (``successor``)
        self.rules = tuple(rules)  # progress rules (``planning.rules``), applied to each new configuration
        self.goals = env.goal_cells
        self.offsets, self.blocked = env.grid.action_offsets(), env.grid.blocked.ravel()
        self.initial = ranker.memory()
        self.stride = 1  # every stride-th configuration along a path keeps its memory (set by the root)
        self.recomputed = 0  # configurations whose memory was recomputed

    def _place(self, cells: np.ndarray) -> None:
        if self.ranker.observes:
            self.env.place(cells)
        else:  # a ranker that needs only who stands where (``DistanceRanker``)
            self.env.occ.place(cells)

    def node(self, cells: np.ndarray, parent: _Node | None) -> _Node:
        """A configuration seen by the policy, its memory carried on from the parent's. The parent's memory is then
        let go unless its depth is a multiple of ``stride`` (``memory_of`` recomputes it when it is needed again)."""
        memory = self.memory_of(parent) if parent else self.initial
        self._place(cells)
        self.ranker.recall(memory)
        prefs = np.asarray(self.ranker.preferences(self.env, None, None), dtype=np.int64)
        memory = self.ranker.memory()
        priority = next_priority(parent.priority if parent else self.shield.priority, self.shield.base,
                                 cells == self.goals)
        if parent is None:  # the stride that keeps one path's memories within MEMORY_BUDGET
            self.stride = max(1, -(-self.max_depth * self.ranker.memory_bytes() // MEMORY_BUDGET))
        elif parent.depth % self.stride:
            parent.memory = _DROPPED
        return _Node(cells, parent, parent.depth + 1 if parent else 0, priority, prefs, memory)

    def memory_of(self, node: _Node) -> Any:
        """``node``'s memory: kept, or recomputed from its nearest ancestor that kept one (``remember`` along the
        parent links, as ``node`` first computed it) and kept until it next has a child."""
        if node.memory is not _DROPPED:
            return node.memory
        chain = []
        while node.memory is _DROPPED:
            chain.append(node)
            node = node.parent
        memory = node.memory
        for on in reversed(chain):
            self._place(on.cells)
            self.ranker.recall(memory)
            self.ranker.remember(self.env)
            memory = self.ranker.memory()
        self.recomputed += len(chain)
        chain[0].memory = memory
        return memory

    def successor(self, top: _Node) -> np.ndarray | None:
        """The configuration PIBT reaches from ``top`` under its next constraint (None: that constraint admits none);
        grows ``top``'s constraint tree by one level below it first."""
        constraint = top.tree.popleft()
        n = len(top.cells)
        if len(constraint) < n:  # the next agent in priority order, to each cell it would take, in its order
            agent = int(top.order[len(constraint)])
            for action in top.prefs[agent]:
                cell = int(top.cells[agent] + self.offsets[action])
                if action >= 0 and not self.blocked[cell]:
                    top.tree.append(constraint + ((agent, cell),))
        fixed = np.full(n, -1, dtype=np.int64)
        for agent, cell in constraint:
            fixed[agent] = cell
        best, least = None, None
        for k in range(self.samples):
            prefs = top.prefs if k == 0 else self.redrawn(top)
            self.env.occ.place(top.cells)  # the shield needs only who stands where
            actions, valid = constrained_actions(self.env, prefs, top.order, fixed)
            if not valid:
                continue
            cells = top.cells + self.offsets[actions]
            if self.samples == 1:  # one PIBT run: nothing to choose between
                return cells
            cost = self.successor_cost(top.cells, cells)
            if least is None or cost < least:
                best, least = cells, cost
        return best

    def redrawn(self, top: _Node) -> np.ndarray:
        """(N, A) the ranker's preferences at ``top`` drawn again (Monte-Carlo configuration generation, LaCAM3:
        Okumura 2024): another draw of its ties, or of its sampled choices, from its memory at ``top``."""
        self._place(top.cells)
        self.ranker.recall(self.memory_of(top))
        return np.asarray(self.ranker.preferences(self.env, None, None), dtype=np.int64)

    def successor_cost(self, cells: np.ndarray, after: np.ndarray) -> int:
        """A successor's cost as LaCAM3's configuration generation scores it: the agents not resting on their goals
        over the step plus the sum of distances to the goals after it (a cell cut off from its goal: the volume)."""
        d = self.env.goal_distances()[np.arange(len(after)), after].astype(np.int64)
        d = np.where(d < 0, self.env.grid.volume, d)
        return int(((cells != self.goals) | (after != self.goals)).sum() + d.sum())

    def neighbourhood(self, cells: np.ndarray) -> np.ndarray:
        """(N, A) who stands (agent index + 1, 0: nobody) on each cell an agent's actions lead to, in ``cells``;
        leaves the environment's occupancy at ``cells``."""
        self.env.occ.place(cells)
        return self.env.occ.occ.ravel()[cells[:, None] + self.offsets[None, :]]

    def run(self, budget: SearchBudget) -> SearchResult:
        deadline = None if budget.seconds is None else time.perf_counter() + budget.seconds
        max_nodes = float("inf") if budget.nodes is None else budget.nodes
        start = self.env.occ.cells.copy()
        root = self.node(start, None)
        explored = {start.tobytes(): root}
        stack, best, generated, found, tried = [root], root, 1, None, 0
        cut = False  # a configuration left with constraints untried because of the step limit
        while stack and generated < max_nodes and tried < STEPS_PER_NODE * max_nodes:
            if deadline is not None and time.perf_counter() >= deadline:
                break
            top = stack[-1]
            if (top.cells == self.goals).all():
                found = top
                break
            if not top.tree or top.depth >= self.max_depth:
                cut = cut or bool(top.tree)
                stack.pop()
                continue
            cells = self.successor(top)
            tried += 1
            if cells is None:
                continue
            known = explored.get(cells.tobytes())
            if known is not None:  # seen before: search on from there (LaCAM*'s reinsertion)
                stack.append(known)
                continue
            child = explored[cells.tobytes()] = self.node(cells, top)
            generated += 1
            stack.append(child)
            for rule in self.rules:  # search on from where a rule changed the search, the farthest back first
                stack.extend(rule.after(self, child, top))
            if (cells == self.goals).sum() > (best.cells == self.goals).sum():
                best = child
        self.env.place(start)
        end, path = found if found is not None else best, []
        while end is not None:
            path.append(end.cells)
            end = end.parent
        exhausted = found is None and not stack and not cut and not self.rules
        return SearchResult(np.stack(path[::-1]), found is not None, generated, exhausted=exhausted)


def lacam(env: MAPFEnv, ranker: RankingPolicy, shield: PibtShield, budget: SearchBudget | int, max_depth: int,
          rules: Sequence[ProgressRule] = (), samples: int = 1) -> SearchResult:
    """Search from where ``env``'s agents stand for a plan that brings every agent to its goal in at most
    ``max_depth`` steps, within ``budget`` (a ``SearchBudget``, or an int: that many configurations, no clock):
    each configuration is ranked by ``ranker``, each search step tries one successor with the shield; ``shield``
    (already reset on the episode) gives PIBT's starting priorities. Without a solution, returns the path to the
    configuration with the most agents on their goals. ``env`` stands at the start again afterwards."""
    budget = budget if isinstance(budget, SearchBudget) else SearchBudget(budget)
    if native_ranked(ranker) and not rules:
        return native_lacam(env, ranker, shield, budget, max_depth, samples)
    return LacamSearch(env, ranker, shield, max_depth, rules, samples).run(budget)


def native_ranked(ranker: RankingPolicy) -> bool:
    """Whether the native loop ranks as ``ranker`` does: shortest-path preferences exactly (not a subclass, which
    may rank otherwise), their ties drawn from numpy's PCG64."""
    return type(ranker) is DistanceRanker and type(ranker.generator.bit_generator) is np.random.PCG64


_WORD = (1 << 64) - 1


def native_lacam(env: MAPFEnv, ranker: DistanceRanker, shield: PibtShield, budget: SearchBudget,
                 max_depth: int, samples: int = 1) -> SearchResult:
    """``LacamSearch.run`` for a ``DistanceRanker`` in the native core (``src/native/lacam.cpp``): the same draws from
    the ranker's generator, which is left where the Python loop leaves it, and the same plan."""
    if shield.priority is None or shield.base is None:
        raise RuntimeError("call shield.reset(env) before a search")
    bits = ranker.generator.bit_generator
    state = bits.state
    pcg = state["state"]
    words = np.array([pcg["state"] >> 64, pcg["state"] & _WORD, pcg["inc"] >> 64, pcg["inc"] & _WORD], np.uint64)
    start = env.occ.cells.copy()
    plan, solved, nodes, exhausted = _native.lacam_search(
        env.grid.blocked, env.grid.pad, start, np.ascontiguousarray(env.goal_cells, dtype=np.int64),
        env.goal_distances(), np.ascontiguousarray(shield.priority, dtype=np.float64),
        np.ascontiguousarray(shield.base, dtype=np.float64), words, -1 if budget.nodes is None else budget.nodes,
        STEPS_PER_NODE, -1.0 if budget.seconds is None else budget.seconds, max_depth, samples, *ranker.guide_for(env))
    pcg["state"] = int(words[0]) << 64 | int(words[1])
    bits.state = state
    env.place(start)
    return SearchResult(np.asarray(plan), bool(solved), int(nodes), exhausted=bool(exhausted))


REFINE_GROUP = 8  # agents replanned together in one round (Li et al. 2021's default neighbourhood size)


def refine(env: MAPFEnv, result: SearchResult, rounds: int, seed: int, horizon: int,
           seconds: float | None = None) -> SearchResult:
    """``result``'s plan with a sum of costs lowered by ``rounds`` rounds of large neighbourhood search (see the
    module), its new paths ending within ``horizon`` steps; unsolved plans and ``rounds`` 0 come back as they are.
    Deterministic for a given ``seed``; with ``seconds``, it also stops once that much wall time has passed (then
    how many rounds ran depends on the machine). The refined plan is valid under the collision model by
    construction."""
    if not result.solved or rounds == 0:
        return result
    horizon = max(horizon, len(result.cells) - 1)
    plan, _, _, _, before, after = _native.refine_plan(env.grid.blocked, env.grid.pad,
                                                       np.ascontiguousarray(result.cells, dtype=np.int64),
                                                       np.ascontiguousarray(env.goal_cells, dtype=np.int64),
                                                       env.goal_distances(), horizon, rounds, REFINE_GROUP, seed,
                                                       -1.0 if seconds is None else seconds)
    return SearchResult(np.asarray(plan), True, result.nodes, (int(before), int(after)))
