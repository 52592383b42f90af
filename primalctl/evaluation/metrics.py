"""Metrics of one episode and aggregates over a cell's episodes (definitions: docs/evaluation.md).

Episode: success (all agents on their goals at the same time within the step limit); episode length
(the makespan when successful, else the step limit, as PRIMAL counted it); sum of costs
(``core.paths.costs``); lower bounds, the sum and the max of the agents' individual shortest distances,
and the ratios of sum of costs and episode length to them; the fraction of agents on goal at the end;
collisions and invalid actions per agent-step; planning time per step; whether the policy proved that no plan
exists (a LaCAM search that generated every reachable configuration: the episode ends there, a failure).
Cell: success rate, mean episode length over all episodes; costs and ratios over successful episodes only
(a failed episode's cost is not a solution's cost); rates per agent-step over all steps of all episodes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from primalctl.core.world import World
from primalctl.evaluation.runner import EpisodeRecord
from primalctl.expert.solution import Solution


@dataclass(frozen=True)
class EpisodeMetrics:
    success: bool
    episode_length: int
    sum_of_costs: int | None  # None: the baseline found no solution
    lb_sum: int
    lb_max: int
    agents: int
    steps: int
    on_goal_fraction: float | None = None  # None for the baseline (no executed episode)
    collisions: int = 0
    invalid_actions: int = 0
    planning_time: float = 0.0  # seconds: policy.act over the episode, or the expert's search
    no_plan: bool = False  # the policy proved that no plan exists (the episode ended there)

    @property
    def soc_ratio(self) -> float | None:
        return ratio(self.sum_of_costs, self.lb_sum)

    @property
    def length_ratio(self) -> float | None:
        return ratio(self.episode_length, self.lb_max)

    @property
    def collisions_per_agent_step(self) -> float:
        return self.collisions / max(self.agents * self.steps, 1)

    @property
    def invalid_per_agent_step(self) -> float:
        return self.invalid_actions / max(self.agents * self.steps, 1)

    @property
    def mean_step_time(self) -> float:
        return self.planning_time / max(self.steps, 1)


def ratio(value: int | None, bound: int) -> float | None:
    """value / bound; 1.0 for 0 / 0 (every agent starts on its goal); None without a value."""
    if value is None:
        return None
    if bound == 0:
        return 1.0 if value == 0 else None
    return value / bound


def lower_bounds(world: World) -> tuple[int, int]:
    """(sum, max) of the agents' individual shortest distances from start to goal."""
    dist = world.padded().distances(world.starts, world.goals)
    return int(dist.sum()), int(dist.max(initial=0))


def episode_metrics(rec: EpisodeRecord) -> EpisodeMetrics:
    lb_sum, lb_max = lower_bounds(rec.world)
    length = rec.makespan if rec.success else rec.max_steps
    return EpisodeMetrics(rec.success, length, rec.sum_of_costs, lb_sum, lb_max, rec.world.num_agents, rec.steps,
                          rec.on_goal_fraction, rec.collisions, rec.invalid_actions, float(rec.step_times.sum()),
                          rec.no_plan)


def solution_metrics(world: World, sol: Solution, max_steps: int) -> EpisodeMetrics:
    """The baseline's metrics: success = solved within the time limit, length = its makespan."""
    lb_sum, lb_max = lower_bounds(world)
    length = sol.makespan if sol.solved else max_steps
    soc = sol.sum_of_costs if sol.solved else None
    return EpisodeMetrics(sol.solved, length, soc, lb_sum, lb_max, world.num_agents, length,
                          planning_time=sol.wall_time)


def _mean(values: Sequence[float | None]) -> float | None:
    kept = [v for v in values if v is not None]
    return float(np.mean(kept)) if kept else None


def aggregate(episodes: Sequence[EpisodeMetrics]) -> dict:
    """A cell's aggregates (see the module docstring for which episodes each one averages)."""
    ok = [m for m in episodes if m.success]
    agent_steps = max(sum(m.agents * m.steps for m in episodes), 1)
    steps = max(sum(m.steps for m in episodes), 1)
    return {
        "episodes": len(episodes),
        "success_rate": len(ok) / len(episodes) if episodes else None,
        "mean_episode_length": _mean([m.episode_length for m in episodes]),
        "mean_makespan_successful": _mean([m.episode_length for m in ok]),
        "mean_sum_of_costs": _mean([m.sum_of_costs for m in ok]),
        "mean_soc_ratio": _mean([m.soc_ratio for m in ok]),
        "mean_makespan_ratio": _mean([m.length_ratio for m in ok]),
        "mean_lb_sum": _mean([m.lb_sum for m in episodes]),
        "mean_lb_max": _mean([m.lb_max for m in episodes]),
        "mean_on_goal_fraction": _mean([m.on_goal_fraction for m in episodes]),
        "collisions_per_agent_step": sum(m.collisions for m in episodes) / agent_steps,
        "invalid_per_agent_step": sum(m.invalid_actions for m in episodes) / agent_steps,
        "mean_step_time_ms": 1e3 * sum(m.planning_time for m in episodes) / steps,
        "mean_planning_time_s": _mean([m.planning_time for m in episodes]),
        "no_plan_episodes": sum(m.no_plan for m in episodes),
    }
