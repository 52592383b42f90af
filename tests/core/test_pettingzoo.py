import pytest

pytest.importorskip("pettingzoo")
from pettingzoo.test import parallel_api_test  # noqa: E402

from primalctl.core.pettingzoo_env import MAPFParallelEnv  # noqa: E402


@pytest.mark.parametrize("kwargs", [dict(num_agents=3, size=6), dict(num_agents=3, size=5, dim=3)])
def test_parallel_api(kwargs):
    parallel_api_test(MAPFParallelEnv(max_steps=30, **kwargs), num_cycles=60)


def test_agents_and_spaces():
    env = MAPFParallelEnv(num_agents=2, size=5)
    obs, infos = env.reset(seed=0)
    assert env.agents == ["agent_0", "agent_1"]
    assert obs["agent_1"]["view"].shape == (4, 11, 11)
    assert env.action_space("agent_0").n == 5
    assert infos["agent_0"]["valid_actions"][0]
