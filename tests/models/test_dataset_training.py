"""`train --data`: imitation from a dataset's stored demonstrations, alone (il_mode replay) or beside DAgger
(replay_share), including the demonstrations solve-expert's LaCAM fallback planned."""

import pytest
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.config import load_config
from primalctl.errors import ConfigError
from primalctl.models.config import TrainConfig
from primalctl.models.trainer import Budget, Trainer

runner = CliRunner()
TINY = {"workers": 4, "rollout": 8, "model": {"conv1": 4, "conv2": 4, "features": 8, "hidden": 16, "lstm": 16},
        "world": {"view_size": 5, "max_steps": 32}, "il_prob": 1.0}


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    path = tmp_path_factory.mktemp("data") / "w.h5"
    for args in (["gen-maps", "--size", "8", "--density", "0.1", "--agents", "3", "--count", "6", "--seed", "2",
                  "--out", str(path)], ["solve-expert", str(path), "--workers", "1", "--fallback", "lacam"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 0, res.output
    return path


def tiny(**changes):
    return load_config(TrainConfig, {**TINY, **changes})


def test_replay_share_splits_imitation_between_stored_demonstrations_and_dagger(dataset, tmp_path):
    kinds = {}
    for share in (0.0, 0.5, 1.0):
        tr = Trainer(tiny(data=str(dataset), il_mode="dagger", replay_share=share), tmp_path / str(share),
                     device="cpu")
        assert sum(tr.collector.source.planners.values()) == 6  # every world's demonstration is loaded
        replayed = 0
        for _ in range(40):
            slot = tr.collector.slots[0]
            tr.collector.start_episode(slot, imitation=True)
            assert slot.imitation
            replayed += slot.labeller is None  # a replay: the stored expert actions, no online labelling
            if slot.labeller is None:
                assert slot.expert is not None and slot.expert_paths is not None
        kinds[share] = replayed
    assert kinds[0.0] == 0 and kinds[1.0] == 40 and 8 <= kinds[0.5] <= 32


def test_training_on_a_dataset_beside_dagger_runs_and_counts_imitation_episodes(dataset, tmp_path):
    tr = Trainer(tiny(data=str(dataset), il_mode="dagger", replay_share=0.5), tmp_path / "run", device="cpu")
    state = tr.train(Budget(steps=400))
    assert state.counters["il_episodes"] > 0 and state.counters["updates"] > 0
    assert tr.collector.mismatches == 0  # every replay followed its demonstration to the end


@pytest.mark.parametrize(("changes", "message"), [
    ({"replay_share": 0.5, "il_mode": "dagger"}, "give --data"),
    ({"replay_share": 0.5, "il_mode": "replay", "data": "x.h5"}, "set il_mode: dagger"),
    ({"replay_share": 1.5, "il_mode": "dagger", "data": "x.h5"}, "replay_share: 1.5 must be in"),
])
def test_replay_share_needs_dagger_and_a_dataset(changes, message):
    with pytest.raises(ConfigError, match=message):
        tiny(**changes)


def test_lacam_demonstrations_of_crowds_replay_to_their_end(tmp_path):
    path = tmp_path / "crowd.h5"
    for args in (["gen-maps", "--size", "12", "--density", "0.3", "--agents", "24", "--count", "2", "--seed", "4",
                  "--out", str(path)],
                 ["solve-expert", str(path), "--workers", "1", "--inflation", "1", "--time-limit", "0.001",
                  "--fallback", "lacam", "--fallback-rounds", "20"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 0, res.output
    tr = Trainer(tiny(data=str(path), il_mode="replay", world={"view_size": 5, "max_steps": 256}), tmp_path / "r",
                 device="cpu")
    assert tr.collector.source.planners.get("lacam", 0) >= 1
    tr.train(Budget(steps=3000))
    assert tr.state.counters["il_episodes"] > 0
    assert tr.collector.mismatches == 0


def test_the_cli_says_how_many_demonstrations_each_planner_made(dataset, tmp_path):
    res = runner.invoke(app, ["train", "--data", str(dataset), "--steps", "64", "--out", str(tmp_path / "r"),
                              "--device", "cpu"])
    assert res.exit_code == 0, res.output
    assert "demonstrations: 6 (6 by odrm)" in res.output


def test_worlds_proven_unsolvable_are_left_out_of_training(tmp_path):
    import numpy as np

    from primalctl.core.dataset import Dataset, DatasetWriter
    from primalctl.core.world import World
    from primalctl.errors import DatasetError

    def corridor_swap(path):  # two agents swapping ends of a dead-end corridor: no plan exists
        obstacles = np.ones((3, 6), dtype=bool)
        obstacles[1, 1:5] = False
        with DatasetWriter(path) as w:
            w.add_world(World(obstacles, np.array([[1, 1], [1, 4]]), np.array([[1, 4], [1, 1]])), {"source": "test"})

    only = tmp_path / "only.h5"
    corridor_swap(only)
    mixed = tmp_path / "mixed.h5"
    res = runner.invoke(app, ["gen-maps", "--size", "8", "--density", "0.1", "--agents", "3", "--count", "3",
                              "--seed", "2", "--out", str(mixed)])
    assert res.exit_code == 0, res.output
    corridor_swap(mixed)
    for path in (only, mixed):
        res = runner.invoke(app, ["solve-expert", str(path), "--workers", "1"])
        assert res.exit_code == 0, res.output
    with Dataset(mixed) as ds:
        assert [ds.solution_status(i) for i in range(len(ds))] == ["solved"] * 3 + ["no_solution"]
    source = Trainer(tiny(data=str(mixed)), tmp_path / "run", device="cpu").collector.source
    assert source.unsolvable == 1 and len(source.worlds) == 3 and len(source.solutions) == 3
    with pytest.raises(DatasetError, match="every 2D world in .* has no solution"):
        Trainer(tiny(data=str(only)), tmp_path / "run2", device="cpu")
    res = runner.invoke(app, ["train", "--data", str(mixed), "--episodes", "1", "--workers", "1",
                              "--out", str(tmp_path / "run3"), "--device", "cpu"])
    assert res.exit_code == 0, res.output
    assert "left out: 1 worlds with no solution" in res.output
