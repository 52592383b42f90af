"""Episode metrics on hand-made episodes (known makespan, cost, success) and cell aggregates."""

import numpy as np
import pytest

from primalctl.core.generators import random_world
from primalctl.core.observation import ObservationSpec
from primalctl.core.paths import costs
from primalctl.core.world import World
from primalctl.evaluation.metrics import EpisodeMetrics, aggregate, episode_metrics, lower_bounds, ratio
from primalctl.evaluation.policy import ExpertReplay, ShortestPathBaseline, world_key
from primalctl.evaluation.runner import run_episode
from primalctl.planning.base import BatchPolicy
from primalctl.planning.shield import replace_invalid


def corridor_world():
    """3x3 empty; agent 0 goes (0,0) -> (0,2); agent 1 starts on its goal (2,0)."""
    return World(np.zeros((3, 3), bool), np.array([[0, 0], [2, 0]]), np.array([[0, 2], [2, 0]]))


def replay(world, steps, max_steps=10):
    paths = np.array(steps)
    return run_episode(ExpertReplay({world_key(world): paths}), world, max_steps, keep_paths=True)


def test_straight_run_has_known_makespan_cost_and_bounds():
    w = corridor_world()
    rec = replay(w, [[[0, 0], [2, 0]], [[0, 1], [2, 0]], [[0, 2], [2, 0]]])
    m = episode_metrics(rec)
    assert rec.success and rec.steps == 2
    assert (m.episode_length, m.sum_of_costs, m.lb_sum, m.lb_max) == (2, 2, 2, 2)
    assert m.soc_ratio == 1.0 and m.length_ratio == 1.0
    assert rec.on_goal_fraction == 1.0 and rec.collisions == 0 and rec.invalid_actions == 0
    assert rec.paths.shape == (3, 2, 2)


def test_agent_leaving_its_goal_pays_until_it_returns():
    w = corridor_world()
    rec = replay(w, [[[0, 0], [2, 0]], [[0, 1], [2, 1]], [[0, 2], [2, 0]]])
    m = episode_metrics(rec)
    assert rec.success and m.sum_of_costs == 4 and m.episode_length == 2
    assert m.soc_ratio == 2.0
    assert (m.sum_of_costs, rec.makespan) == costs(rec.paths, w.goals)


def test_failed_episode_counts_the_step_limit_as_its_length():
    w = corridor_world()
    rec = replay(w, [[[0, 0], [2, 0]], [[0, 1], [2, 0]], [[0, 2], [2, 0]]], max_steps=1)
    m = episode_metrics(rec)
    assert not rec.success and rec.steps == 1
    assert m.episode_length == 1 and rec.on_goal_fraction == 0.5
    assert (rec.sum_of_costs, rec.makespan) == costs(rec.paths, w.goals)


def test_everyone_on_goal_at_start_is_an_immediate_success():
    w = World(np.zeros((2, 2), bool), np.array([[0, 0]]), np.array([[0, 0]]))
    rec = run_episode(ShortestPathBaseline(), w, 5)
    m = episode_metrics(rec)
    assert rec.success and rec.steps == 0 and m.episode_length == 0 and m.sum_of_costs == 0
    assert m.soc_ratio == 1.0


class IntoTheWall(BatchPolicy):
    name = "wall"

    def reset(self, env):
        pass

    def act(self, env, obs, info):
        return np.full(env.world.num_agents, 2)  # -1 along axis 0: off the map from row 0


def test_invalid_actions_become_stays_and_are_counted():
    w = World(np.zeros((1, 4), bool), np.array([[0, 0], [0, 3]]), np.array([[0, 1], [0, 2]]))
    rec = run_episode(IntoTheWall(), w, 6)
    m = episode_metrics(rec)
    assert rec.invalid_actions == 12 and rec.collisions == 0
    assert m.invalid_per_agent_step == 1.0
    assert not rec.success and rec.on_goal_fraction == 0.0
    assert rec.step_times.shape == (6,) and (rec.step_times >= 0).all()


class Right(BatchPolicy):
    name = "right"

    def reset(self, env):
        pass

    def act(self, env, obs, info):
        return np.full(env.world.num_agents, 3)  # +1 along axis 1


def test_under_primals_protocol_the_mask_only_counts_and_a_later_agent_follows_into_a_held_cell():
    # B (agent 1) stands behind A (agent 0); stepping in index order, A moves first and B follows into the cell
    # A left, which the valid-action mask forbade when the step began
    w = World(np.zeros((1, 4), bool), np.array([[0, 1], [0, 0]]), np.array([[0, 3], [0, 2]]))
    rec = run_episode(Right(), w, 6, collision_system="sequential")
    assert rec.success and rec.steps == 2 and rec.invalid_actions == 2  # B twice into the cell A is leaving
    assert rec.collisions == 0
    masked = run_episode(Right(), w, 6)  # all at once, the forbidden move replaced by a stay: B waits a step
    assert masked.success and masked.steps == 3


def test_replace_invalid_keeps_valid_actions():
    valid = np.array([[1, 1, 0], [1, 0, 1]], bool)
    actions, bad = replace_invalid(np.array([1, 1]), valid)
    assert actions.tolist() == [1, 0] and bad == 1
    actions, bad = replace_invalid(np.array([7, -1]), valid)
    assert actions.tolist() == [0, 0] and bad == 2


def test_an_episode_with_no_plan_ends_at_once_and_says_so():
    """The search proves that two agents walled into a two-cell strip can never swap: the runner ends the episode at
    its first step (not at the step limit), and the episode fails with ``no_plan``, which the cell counts."""
    from primalctl.planning.lacam import SearchBudget
    from primalctl.planning.shield import DistanceRanker
    from primalctl.planning.shielded import Searched

    stuck = World(np.array([[False, False]]), np.array([[0, 0], [0, 1]]), np.array([[0, 1], [0, 0]]))
    rec = run_episode(Searched(DistanceRanker(0), SearchBudget(2000)), stuck, 256)
    assert rec.no_plan and not rec.success and rec.steps == 0 and len(rec.step_times) == 1
    m = episode_metrics(rec)
    assert m.no_plan and m.episode_length == 256
    solvable = run_episode(Searched(DistanceRanker(0), SearchBudget(2000)), corridor_world(), 256)
    assert solvable.success and not solvable.no_plan
    assert aggregate([m, episode_metrics(solvable)])["no_plan_episodes"] == 1


def test_runner_costs_match_the_path_validators_costs():
    w = random_world(np.random.default_rng(4), 2, 12, 0.2, 10)
    rec = run_episode(ShortestPathBaseline(), w, 60, keep_paths=True)
    assert (rec.sum_of_costs, rec.makespan) == costs(rec.paths, w.goals)
    lb_sum, lb_max = lower_bounds(w)
    assert lb_sum == int(w.padded().distances(w.starts, w.goals).sum()) and lb_max <= 22


def test_aggregate_averages_costs_over_successes_and_lengths_over_all():
    ok = EpisodeMetrics(True, 10, 30, 20, 8, 4, 10, 1.0, 2, 0, 0.02)
    bad = EpisodeMetrics(False, 256, 500, 20, 8, 4, 256, 0.5, 6, 4, 0.30)
    agg = aggregate([ok, bad])
    assert agg["episodes"] == 2 and agg["success_rate"] == 0.5
    assert agg["mean_episode_length"] == 133.0
    assert agg["mean_sum_of_costs"] == 30 and agg["mean_soc_ratio"] == 1.5
    assert agg["mean_makespan_ratio"] == 10 / 8
    assert agg["mean_on_goal_fraction"] == 0.75
    assert agg["collisions_per_agent_step"] == pytest.approx(8 / (4 * 266))
    assert agg["invalid_per_agent_step"] == pytest.approx(4 / (4 * 266))
    assert agg["mean_step_time_ms"] == pytest.approx(1e3 * 0.32 / 266)


def test_aggregate_without_successes_has_no_costs():
    bad = EpisodeMetrics(False, 64, 100, 20, 8, 4, 64)
    agg = aggregate([bad])
    assert agg["success_rate"] == 0.0 and agg["mean_sum_of_costs"] is None and agg["mean_soc_ratio"] is None


def test_ratio_edge_cases():
    assert ratio(None, 3) is None and ratio(0, 0) == 1.0 and ratio(3, 0) is None and ratio(6, 3) == 2.0


def test_a_policy_sets_the_view_side_it_was_trained_with():
    import numpy as np

    from primalctl.core.world import World
    from primalctl.evaluation.policy import ShortestPathBaseline
    from primalctl.evaluation.runner import run_episode

    class SevenView(ShortestPathBaseline):
        seen: list = []

        observation = ObservationSpec(2, 7)

        def act(self, env, obs, info):
            self.seen.append(obs["view"].shape[-1])
            return super().act(env, obs, info)

    world = World(np.zeros((6, 6), bool), np.array([[0, 0]]), np.array([[0, 3]]))
    policy = SevenView()
    assert run_episode(policy, world, 20).success
    assert set(policy.seen) == {7}
