"""Training for the shield (issue: learning that adds to PIBT): DAgger episodes acted through the PIBT shield
(``dagger_shield: pibt``) and the listwise imitation loss (``il_loss: listwise``, Plackett-Luce / ListMLE)."""

import itertools

import numpy as np
import pytest
import torch

from primalctl.config import load_config
from primalctl.core.env import MAPFEnv
from primalctl.errors import ConfigError
from primalctl.models.config import TrainConfig
from primalctl.models.losses import listwise_nll, make_batch
from primalctl.models.rollout import teaching_ranks
from primalctl.models.trainer import Trainer
from primalctl.planning.shield import distance_first, move_distances

from .test_training import TINY


def tiny(**changes):
    return load_config(TrainConfig, {**TINY, **changes})


def brute_force_nll(logits: np.ndarray, ranking: list[int]) -> float:
    """-log P(ranking) under Plackett-Luce over the ranked actions only, one factor per position."""
    left, total = list(ranking), 0.0
    for a in ranking:
        z = np.log(np.exp(logits[left]).sum())
        total += z - logits[a]
        left.remove(a)
    return total


def test_listwise_nll_is_the_plackett_luce_likelihood_of_the_listed_actions():
    rng = np.random.default_rng(0)
    logits = rng.normal(size=(6, 5))
    rankings = [[2, 0, 1, 3, 4], [4, 3], [1], [], [0, 4, 2], [3, 1, 0, 2]]
    ranks = np.full((6, 5), -1)
    for i, r in enumerate(rankings):
        ranks[i, : len(r)] = r
    got = listwise_nll(torch.tensor(logits), torch.tensor(ranks))
    expected = [brute_force_nll(logits[i], r) for i, r in enumerate(rankings)]
    np.testing.assert_allclose(got.numpy(), expected, rtol=1e-10, atol=1e-12)
    assert got[2] == 0 and got[3] == 0  # one action listed, or none: nothing to choose


def test_the_best_ordered_logits_are_the_most_likely():
    ranks = torch.tensor([[3, 1, 0, 4, 2]])
    nll = {perm: listwise_nll(torch.tensor([perm], dtype=torch.float64), ranks).item()
           for perm in itertools.permutations([0.0, 1.0, 2.0, 3.0, 4.0])}
    best = min(nll, key=nll.get)
    assert [best[a] for a in ranks[0]] == [4.0, 3.0, 2.0, 1.0, 0.0]


def test_teaching_ranks_put_the_label_first_then_moves_by_distance_and_leave_walls_out():
    env = MAPFEnv(dim=2, size=8, density=0.3, num_agents=6, copy_obs=False)
    env.reset(seed=3)
    labels = np.array([0, 1, 2, 3, 4, 0])
    ranks = teaching_ranks(env, labels)
    d = move_distances(env, np.broadcast_to(np.arange(5), (6, 5)))
    for i in range(6):
        listed = [a for a in ranks[i] if a >= 0]
        if np.isfinite(d[i, labels[i]]):
            assert listed[0] == labels[i]
        rest = [a for a in listed if a != labels[i]]
        assert all(d[i, a] <= d[i, b] for a, b in zip(rest, rest[1:], strict=False))
        assert set(listed) | {labels[i]} >= {a for a in range(5) if np.isfinite(d[i, a])}
        assert all(np.isfinite(d[i, a]) or a == labels[i] for a in listed)


def test_listwise_distance_teaches_the_order_the_shield_acts_on():
    env = MAPFEnv(dim=2, size=8, density=0.3, num_agents=6, copy_obs=False)
    env.reset(seed=3)
    d = move_distances(env, np.broadcast_to(np.arange(5), (6, 5)))
    wanted = np.array([0, 1, 2, 3, 4, 0])  # labels are moves into free cells (the labeller's replace_invalid)
    labels = np.where(np.isfinite(d[np.arange(6), wanted]), wanted, 0)
    within = teaching_ranks(env, labels, within_distance=True)
    # the shield re-orders a ranking distance first, keeping its order among equals: the label's ranking
    # re-ordered so is exactly what listwise_distance teaches
    np.testing.assert_array_equal(distance_first(env, teaching_ranks(env, labels)), within)
    for i in range(6):
        near = [a for a in within[i] if a >= 0 and d[i, a] == d[i, labels[i]]]
        assert near[0] == labels[i]
    assert (within != teaching_ranks(env, labels)).any()  # some label is not among its agent's nearest moves


def test_config_errors_name_the_key():
    with pytest.raises(ConfigError, match="dagger_shield: pibt shields the policy's DAgger episodes"):
        tiny(dagger_shield="pibt")
    with pytest.raises(ConfigError, match="il_focal_gamma: focuses the cross-entropy loss"):
        tiny(il_loss="listwise", il_focal_gamma=2.0)
    with pytest.raises(ConfigError, match="il_focal_gamma: focuses the cross-entropy loss"):
        tiny(il_loss="listwise_distance", il_focal_gamma=2.0)
    with pytest.raises(ConfigError, match="dagger_shield: 'lacam' is not one of"):
        tiny(il_mode="dagger", dagger_shield="lacam")


@pytest.mark.parametrize("greedy", [0.0, 1.0])
def test_shielded_dagger_episodes_never_have_a_move_refused_and_train_listwise(tmp_path, greedy):
    """DAgger episodes acted through the PIBT shield: the environment refuses none of the team's moves (the
    shield plans them under the collision model), every state is labelled by the expert, and the listwise
    loss trains on rankings that start with those labels."""
    cfg = tiny(il_mode="dagger", il_prob=1.0, dagger_shield="pibt", il_loss="listwise", dagger_greedy=greedy)
    tr = Trainer(cfg, tmp_path / "run", device="cpu")
    collisions = []
    real_step = MAPFEnv.step

    def counting(env, actions):
        out = real_step(env, actions)
        collisions.append(int(out[4]["collisions"].sum()))
        return out

    MAPFEnv.step = counting
    try:
        segs, _ = tr.collector.collect()
    finally:
        MAPFEnv.step = real_step
    assert collisions and sum(collisions) == 0
    assert segs and all(s.imitation and len(s.ranks) == len(s) for s in segs)
    for seg in segs:
        for labels, ranks in zip(seg.actions, seg.ranks, strict=True):
            assert (ranks[:, 0] == labels).all()
    batch = make_batch(segs, cfg.gamma, torch.device("cpu"))
    assert batch.ranks is not None and batch.ranks.shape == (*batch.actions.shape, 5)
    row = tr.update()
    assert np.isfinite(row["loss_imitation"]) and row["loss_imitation"] > 0


@pytest.mark.parametrize("over, system", [("valid", "block_both"), ("all", "block_both"), ("all", "sequential")])
def test_greedy_dagger_over_all_actions_acts_as_unshielded_eval(tmp_path, over, system):
    """``dagger_greedy_over: all``: a greedy DAgger episode takes the network's argmax over every action and a
    refused one stands still, as `eval --shield none` does; ``valid`` takes the best valid action instead.
    Under ``world.collision_system: sequential`` (PRIMAL's protocol) the environment gets the argmax itself and
    refuses what it must, as eval's runner does."""
    cfg = tiny(il_mode="dagger", il_prob=1.0, dagger_greedy=1.0, dagger_greedy_over=over,
               world={**TINY["world"], "collision_system": system})
    tr = Trainer(cfg, tmp_path / "run", device="cpu")
    first, second = 3, 1  # the network's order: action 3, then 1, then the rest
    with torch.no_grad():
        tr.net.policy.weight.zero_()
        tr.net.policy.bias.copy_(torch.tensor([-10.0, 5.0, -10.0, 10.0, -10.0]))
    seen = []
    real_step = MAPFEnv.step

    def recording(env, actions):
        assert env.config.collision_system == system
        seen.append((env.observer.valid.astype(bool).copy(), np.asarray(actions).copy()))
        return real_step(env, actions)

    MAPFEnv.step = recording
    try:
        tr.collector.collect()
    finally:
        MAPFEnv.step = real_step
    cases = 0
    for valid, actions in seen:
        for v, a in zip(valid, actions, strict=True):
            if not v[first] and v[second]:  # the first choice refused, the second allowed
                cases += 1
                assert a == {"valid": second, "all": 0, "sequential": first}[over if system != "sequential" else system]
            elif v[first]:
                assert a == first
    assert cases > 0


def test_dagger_greedy_over_all_needs_greedy_unshielded_dagger():
    with pytest.raises(ConfigError, match="dagger_greedy_over: all"):
        tiny(il_mode="dagger", dagger_greedy=0.0, dagger_greedy_over="all")
    with pytest.raises(ConfigError, match="dagger_greedy_over: all"):
        tiny(il_mode="dagger", dagger_greedy=1.0, dagger_shield="pibt", dagger_greedy_over="all")


def test_taught_rankings_are_taken_before_the_step(tmp_path):
    """The taught rankings describe the state the labels are for: the collector builds them before the environment
    steps."""
    from primalctl.models import rollout

    cfg = tiny(il_mode="dagger", il_prob=1.0, il_loss="listwise", dagger_greedy=1.0)
    tr = Trainer(cfg, tmp_path / "run", device="cpu")
    seen, stepped = {}, {}
    real_ranks, real_step = rollout.teaching_ranks, MAPFEnv.step

    def recording_ranks(env, labels, within_distance=False):
        seen.setdefault(id(env), []).append(env.occ.cells.copy())
        return real_ranks(env, labels, within_distance)

    def recording_step(env, actions):
        stepped.setdefault(id(env), []).append(env.occ.cells.copy())
        return real_step(env, actions)

    rollout.teaching_ranks, MAPFEnv.step = recording_ranks, recording_step
    try:
        segs, _ = tr.collector.collect()
    finally:
        rollout.teaching_ranks, MAPFEnv.step = real_ranks, real_step
    assert seen and seen.keys() == stepped.keys()
    for key, cells in seen.items():
        assert len(cells) == len(stepped[key])
        assert all(np.array_equal(a, b) for a, b in zip(cells, stepped[key], strict=True))
    assert all(len(s.ranks) == len(s) for s in segs)
    for seg in segs:
        for labels, ranks in zip(seg.actions, seg.ranks, strict=True):
            assert (ranks[:, 0] == labels).all()
