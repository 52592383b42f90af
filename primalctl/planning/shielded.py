"""Ranking policies and the mechanisms that turn their preferences into moves (docs/evaluation.md).

A ``RankingPolicy`` (``planning.base``) gives every agent's actions in its order of preference. ``Shielded`` turns
them into one collision-free joint move per step with the PIBT shield (``planning.shield``); ``Searched`` plans a whole
episode with LaCAM over the same shield (``planning.lacam``); ``DistanceGuided`` re-orders a policy's ranks distance
first, so that the policy breaks the ties of PIBT's shortest-path order; ``planning.shield.DistanceRanker`` is PIBT's
own order.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.observation import ObservationSpec
from primalctl.planning.base import BatchPolicy, RankingPolicy
from primalctl.planning.lacam import LACAM_RESTART_NODES, SearchBudget, SearchResult, lacam, refine
from primalctl.planning.rules import ProgressRule, progress_rule
from primalctl.planning.shield import (
    EpisodeGuide,
    PibtShield,
    distance_first,
    episode_seed,
    guided,
    move_distances,
    open_first_choice,
)


class Shielded(BatchPolicy):
    """A ranking policy whose preferences the PIBT collision shield turns into moves (``planning.shield``).

    Its moves are valid under the collision model by construction and include following and pushing, which the
    observation's stricter valid-action mask forbids, so the runner does not replace any (``replace_invalid``).
    """

    replace_invalid = False

    def __init__(self, ranker: RankingPolicy, seed: int = 0, name: str | None = None) -> None:
        self.ranker = ranker
        self.shield = PibtShield(seed)
        self.name = name or f"{ranker.name}, PIBT shield"

    @property
    def observation(self) -> ObservationSpec | None:
        """The ranker's: what the environment must observe with."""
        return self.ranker.observation

    def reset(self, env: MAPFEnv) -> None:
        self.ranker.reset(env)
        self.shield.reset(env)

    def act(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        return self.shield(env, self.ranker.preferences(env, obs, info))


def home(env: MAPFEnv, found: SearchResult) -> int:
    """Agents on their goals at the end of ``found``'s plan."""
    return int((found.cells[-1] == env.goal_cells).sum())


class Searched(BatchPolicy):
    """A ranking policy planning with LaCAM (``planning.lacam``): at its first step of an episode it searches for a plan
    that brings the whole team home within the step limit and ``budget`` (configurations, each ranked by the policy,
    and seconds), refines a plan found with ``refine`` rounds of large neighbourhood search (``planning.lacam.refine``,
    not bounded by the budget's seconds), then follows it (without a solution, its best partial plan, then it
    stays; when the search proved that no plan exists, ``no_plan``). The search's and the refinement's time count in
    the first step's time."""

    replace_invalid = False

    def __init__(self, ranker: RankingPolicy, budget: SearchBudget, refine: int = 0, seed: int = 0,
                 name: str | None = None, rules: Sequence[ProgressRule] = (), samples: int = 1,
                 refine_seconds: float | None = None, restart_nodes: int | None = LACAM_RESTART_NODES) -> None:
        self.ranker = ranker
        # configurations of a search's first try; each try that finds no plan is followed by one twice as large with
        # other PIBT priorities, while the budget lasts (None: one try with the whole budget)
        self.restart_nodes = restart_nodes
        self.budget = budget
        self.samples = samples  # PIBT runs per successor configuration, the cheapest kept (``planning.lacam``)
        self.rules = list(rules)  # progress rules of the search (``planning.rules``)
        self.refine = refine
        self.refine_seconds = refine_seconds  # the refinement's wall-time bound (None: its rounds alone)
        self.seed = seed
        self.shield = PibtShield(seed)
        self.name = name or f"{ranker.name}, LaCAM"
        self.plan: np.ndarray | None = None
        self.nodes = 0
        self.no_plan = False

    @property
    def observation(self) -> ObservationSpec | None:
        """The ranker's: what the environment must observe with."""
        return self.ranker.observation

    def reset(self, env: MAPFEnv) -> None:
        self.ranker.reset(env)
        self.shield.reset(env)
        self.plan = None
        self.no_plan = False

    def search(self, env: MAPFEnv) -> SearchResult:
        """LaCAM's first plan (not refined) from where ``env``'s agents stand, within the step limit left and the
        budget, with this stage's ranker, shield and progress rules (after ``reset(env)``).

        The search restarts (Gomes, Selman and Kautz, "Boosting combinatorial search through randomization", AAAI
        1998): a depth-first search's time to a plan is heavy-tailed, and a try that has spent ``restart_nodes``
        configurations (at least the step limit) without one is dropped for a fresh search from the start, with
        PIBT's priorities drawn anew and twice the configurations, until the budget is spent. Without a plan, the
        best partial plan of any try (the most agents on their goals); a try that generated every reachable
        configuration proves none exists."""
        horizon = env.config.max_steps - env.steps
        total, seconds = self.budget.nodes_for(env.config.max_steps), self.budget.seconds
        if not self.restart_nodes:  # one try with the whole budget
            return lacam(env, self.ranker, self.shield, SearchBudget(total, seconds), horizon, self.rules,
                         self.samples)
        deadline = None if seconds is None else time.perf_counter() + seconds
        # a first try at least as large as the step limit: a plan may need as many configurations as it has steps
        size = max(self.restart_nodes, env.config.max_steps)
        best, spent, draw = None, 0, 0
        while True:
            left = None if deadline is None else deadline - time.perf_counter()
            nodes = size if total is None else min(size, total - spent)
            if draw:
                self.ranker.reset(env)
                self.shield.reset(env, draw)
            found = lacam(env, self.ranker, self.shield, SearchBudget(nodes, left), horizon, self.rules,
                          self.samples)
            spent += found.nodes
            if best is None or found.solved or home(env, found) > home(env, best):
                best = found
            if found.solved or found.exhausted or (total is not None and spent >= total):
                break
            if deadline is not None and time.perf_counter() >= deadline:
                break
            draw, size = draw + 1, 2 * size
        return dataclasses.replace(best, nodes=spent)

    def refined(self, env: MAPFEnv, found: SearchResult, rounds: int | None = None) -> SearchResult:
        """``found`` after ``rounds`` (None: this stage's ``refine``) rounds of LNS, drawn from a seed of this stage's
        and the world's (``episode_seed``)."""
        rounds = self.refine if rounds is None else rounds
        return refine(env, found, rounds, episode_seed(self.seed + 2, env), env.config.max_steps - env.steps,
                      self.refine_seconds)

    def plan_for(self, env: MAPFEnv) -> SearchResult:
        """The plan this stage follows from where ``env``'s agents stand: the search's, refined."""
        return self.refined(env, self.search(env))

    def act(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        if self.plan is None:
            found = self.plan_for(env)
            self.plan, self.nodes, self._start = found.cells, found.nodes, env.steps
            self.no_plan = found.exhausted
        t = env.steps - self._start
        if t + 1 >= len(self.plan):
            return np.zeros(env.config.num_agents, dtype=np.int64)
        step = self.plan[t + 1] - self.plan[t]
        return np.argmax(step[:, None] == env.grid.action_offsets()[None, :], axis=1)


class DistanceGuided(RankingPolicy):
    """A ranking policy's preferences re-ordered distance first (``planning.shield.distance_first``): the policy
    breaks the ties of PIBT's shortest-path order. With ``guide_margin`` (not None), on a cell of its guide path
    (``planning.shield.EpisodeGuide``, laid at each episode's first ranking) an agent prefers the path's next move
    before those.

    ``contested``: before each ranking, tell the policy (``RankingPolicy.focus``) which agents its order can move:
    those with another agent in view (the shield may push them off their first choice, so every rank may count)
    and those whose first choice is open (``planning.shield.open_first_choice``). An agent alone in view with its
    first choice fixed takes that move whatever the policy says, so a network need not score it (the search keeps
    its last ranks and recurrent state); only for a ranker that observes."""

    def __init__(self, ranker: RankingPolicy, guide_margin: int | None = None, seed: int = 0,
                 contested: bool = False) -> None:
        self.ranker = ranker
        self.name = ranker.name
        self.guide = EpisodeGuide(guide_margin, seed)
        self.contested = contested and ranker.observes

    def _focus(self, env: MAPFEnv, distances: np.ndarray | None = None) -> None:
        if self.contested:
            n = env.config.num_agents
            in_view = env.observer.view[:, 1].reshape(n, -1).any(axis=1)  # channel 1: the other agents
            self.ranker.focus(in_view | open_first_choice(env, self.guide.paths(env)[0], distances))

    @property
    def observation(self) -> ObservationSpec | None:
        return self.ranker.observation

    @property
    def observes(self) -> bool:
        return self.ranker.observes

    def memory(self) -> Any:
        return self.ranker.memory()

    def recall(self, memory: Any) -> None:
        self.ranker.recall(memory)

    def memory_bytes(self) -> int:
        return self.ranker.memory_bytes()

    def remember(self, env: MAPFEnv) -> None:
        self._focus(env)
        self.ranker.remember(env)

    def reset(self, env: MAPFEnv) -> None:
        self.ranker.reset(env)
        self.guide.reset()

    def preferences(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        distances = move_distances(env)  # every action's, for the focus and the re-ordering alike
        self._focus(env, distances)
        ranks = distance_first(env, self.ranker.preferences(env, obs, info), distances)
        return guided(env, ranks, *self.guide.paths(env))


def guided_move(shield: PibtShield, env: MAPFEnv, preferences: np.ndarray) -> np.ndarray:
    """The joint move of eval's PIBT stage, ``Shielded(DistanceGuided(ranker))``, from preferences a ranker gave
    elsewhere (a rollout that ranks many teams in one batch): re-ordered distance first, then the shield."""
    return shield(env, distance_first(env, preferences))


def shielded(ranker: RankingPolicy, inference: Any, name: str | None = None) -> Shielded | Searched:
    """``ranker`` under a resolved ``evaluation.inference.Inference``'s shield: 'pibt' (one step at a time) or
    'lacam' (a search over whole plans within its budget, with its progress rule, refined with its ``lacam_refine``
    rounds of large neighbourhood search); a time limit and a rule show in the name."""
    if inference.shield == "lacam":
        budget, rounds, rule = inference.budget, inference.lacam_refine, inference.progress_rule
        samples = inference.lacam_samples
        clock = f" {budget.seconds:g} s" if budget.seconds is not None else ""
        ruled = f" ({rule})" if rule else ""
        runs = f" x{samples} PIBT" if samples > 1 else ""
        seconds = inference.refine_time_limit
        lns = f" + LNS {rounds}" + (f" {seconds:g} s" if seconds is not None else "") if rounds else ""
        suffix = f", LaCAM{clock}{runs}{ruled}{lns}"
        rules = [progress_rule(rule)] if rule else []
        return Searched(ranker, budget, rounds, name=name and f"{name}{suffix}", rules=rules, samples=samples,
                        refine_seconds=seconds, restart_nodes=inference.lacam_restart or None)
    return Shielded(ranker, name=name and f"{name}, PIBT shield")
