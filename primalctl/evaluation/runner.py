"""One evaluation episode: a team policy on a world until every agent is on its goal or the step limit.

Per step the runner times ``policy.act`` (and ends the episode where the policy proves that no plan exists),
replaces actions the valid-action mask forbids by stay and counts them (paper 5.2; skipped for policies with
``replace_invalid = False``; under ``sequential``, PRIMAL's protocol, only counted: the environment refuses them as
it steps the agents in turn), counts the moves the collision model refused, and keeps each agent's last step off
its goal, so the sum of costs needs no stored trajectory. Trajectories (T+1, N, D) are kept on request (for
--save-paths and --animate); the environment refuses colliding moves, so a recorded trajectory is always legal.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.world import World
from primalctl.evaluation.policy import BatchPolicy
from primalctl.planning.shield import replace_invalid


@dataclass(frozen=True)
class EpisodeRecord:
    """What happened in one episode (raw counts; ``metrics.episode_metrics`` turns them into rates)."""

    world: World
    max_steps: int
    success: bool  # all agents on their goals at the same time, within max_steps
    steps: int  # environment steps taken
    sum_of_costs: int  # per agent: last step off its goal + 1 (core.paths.costs)
    makespan: int  # the largest of those
    on_goal_fraction: float  # at the end of the episode
    collisions: int  # refused moves, summed over agents and steps
    invalid_actions: int  # actions the valid-action mask forbade (replaced by stay)
    step_times: np.ndarray  # (steps,) seconds spent in policy.act per step
    paths: np.ndarray | None  # (steps+1, N, D) when kept
    no_plan: bool = False  # the policy proved that no plan exists (``BatchPolicy.no_plan``): the episode ended there


class _Recorder:
    """Trajectory (optional) and each agent's last step off its goal."""

    def __init__(self, env: MAPFEnv, max_steps: int, keep: bool) -> None:
        world = env.world
        self.goals = world.goals
        self.last_off = np.full(world.num_agents, -1, dtype=np.int64)
        dtype = np.int16 if max(world.shape) < 2**15 else np.int32
        self.paths = np.empty((max_steps + 1, world.num_agents, world.dim), dtype) if keep else None
        self.record(env, 0)

    def record(self, env: MAPFEnv, t: int) -> None:
        positions = env.positions
        self.last_off[(positions != self.goals).any(axis=1)] = t
        if self.paths is not None:
            self.paths[t] = positions

    def costs(self) -> tuple[int, int]:
        per_agent = self.last_off + 1
        return int(per_agent.sum()), int(per_agent.max(initial=0))


def run_episode(policy: BatchPolicy, world: World, max_steps: int, *, pred_steps: int = 0, view_size: int = 11,
                keep_paths: bool = False, collision_system: str = "block_both") -> EpisodeRecord:
    """Roll ``policy`` on ``world`` for at most ``max_steps`` steps; a policy with an ``observation`` spec (a trained
    network) sets every observation keyword it was trained with but ``pred_steps``, which the caller gives and
    ``policy.reset`` checks. ``collision_system``: see docs/collision-model.md."""
    trained = policy.observation.env_kwargs() if policy.observation is not None else {}
    observation = {"view_size": view_size, **trained, "pred_steps": pred_steps}  # a wrong pred_steps fails at reset
    env = MAPFEnv(world=world, max_steps=max_steps, copy_obs=False, collision_system=collision_system, **observation)
    obs, info = env.reset(options={"world": world})
    policy.reset(env)
    masked = policy.replace_invalid
    # PRIMAL's protocol moves the agents one at a time, so a move into a cell held now may still succeed (the
    # holder, earlier in index order, leaves first): the environment refuses what it must, and the mask only counts
    sequential = collision_system == "sequential"
    rec = _Recorder(env, max_steps, keep_paths)
    times = np.zeros(max_steps)
    collisions = invalid = 0
    done = bool(info["on_goal"].all())
    success = done
    while not done:
        t0 = time.perf_counter()
        actions = policy.act(env, obs, info)
        times[env.steps] = time.perf_counter() - t0
        if policy.no_plan:  # no plan brings the team home from here: stop instead of running to the step limit
            break
        if masked:
            allowed, bad = replace_invalid(actions, info["valid_actions"])
            actions = actions if sequential else allowed
            invalid += bad
        obs, _, success, truncated, info = env.step(actions)
        collisions += int(info["collisions"].sum())
        rec.record(env, env.steps)
        done = success or truncated
    soc, makespan = rec.costs()
    paths = rec.paths[: env.steps + 1].copy() if rec.paths is not None else None
    used = env.steps + int(policy.no_plan)  # the step that found no plan took time too
    return EpisodeRecord(world, max_steps, bool(success), env.steps, soc, makespan, float(info["on_goal"].mean()),
                         collisions, invalid, times[:used].copy(), paths, bool(policy.no_plan))
