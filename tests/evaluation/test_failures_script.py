"""benchmarks/learning/failures.py: how the stuck agents of failed episodes fail, on hand-made trajectories."""

import subprocess
import sys
from pathlib import Path

import numpy as np

from primalctl.core.pathsfile import write_episodes
from primalctl.core.world import World

SCRIPT = Path(__file__).parents[2] / "benchmarks" / "learning" / "failures.py"
sys.path.insert(0, str(SCRIPT.parent))
from failures import JAM, classify, episode_kind  # noqa: E402


def _episode():
    """10x10, 40 steps: agent 0 reaches its goal (0, 0) and stays; agent 1 stands at (0, 1), beside it, all
    along; agent 2 goes back and forth between (5, 5) and (5, 6), far from everyone; agent 3 walks to its
    goal (9, 3) in time."""
    t = 41
    paths = np.zeros((t, 4, 2), dtype=np.int64)
    paths[:, 0] = (0, 0)
    paths[:, 1] = (0, 1)
    paths[:, 2] = [(5, 5 + k % 2) for k in range(t)]
    paths[:, 3] = [(9, min(k, 3)) for k in range(t)]
    goals = np.array([(0, 0), (4, 1), (9, 9), (9, 3)])
    return paths, goals


def test_classifies_a_waiting_blocked_agent_and_an_oscillating_lonely_one():
    paths, goals = _episode()
    assert classify(paths, goals, window=30) == [(1, "waits", "near an agent on its goal"),
                                                 (2, "oscillates", "alone")]
    moved = paths.copy()
    moved[-30:, 2] = [(k % 10, 5 + k // 10) for k in range(30)]  # agent 2 now covers ground
    assert classify(moved, goals, window=30)[1] == (2, "moves", "alone")
    assert classify(paths[:, [0, 3]], goals[[0, 3]]) == []  # everyone arrived: nobody is stuck


def test_kinds_of_failed_episodes():
    paths, goals = _episode()
    assert episode_kind(paths, goals) == "way blocked"  # agents 1 and 2 are off their goals, both goals free
    traded = goals.copy()
    traded[1] = paths[-1, 2]  # agent 2 now ends on agent 1's goal
    assert episode_kind(paths, traded) == "trade places"
    assert episode_kind(paths[:, [0, 3]], goals[[0, 3]]) is None
    home = goals.copy()
    home[1] = paths[-1, 0]  # agent 1's goal is where agent 0 stands at home: not a trade, agent 0 is done
    home[0] = paths[-1, 0]
    assert episode_kind(paths, home) == "way blocked"
    n = JAM
    crowd = np.zeros((3, n, 2), dtype=np.int64)
    crowd[:, :, 1] = np.arange(n)
    assert episode_kind(crowd, crowd[0] + [1, 0]) == "jam"  # all n off their goals
    assert episode_kind(crowd[:, 1:], crowd[0, 1:] + [1, 0]) == "way blocked"  # one fewer


def test_prints_the_table_over_a_paths_file(tmp_path):
    paths, goals = _episode()
    world = World(np.zeros((10, 10), dtype=bool), paths[0], goals)
    ok = World(np.zeros((10, 10), dtype=bool), paths[0][[0, 3]], goals[[0, 3]])
    file = write_episodes(tmp_path / "paths.h5", [(world, paths, {"success": False}),
                                                  (ok, paths[:, [0, 3]], {"success": True})])
    out = subprocess.run([sys.executable, str(SCRIPT), str(file)], capture_output=True, text=True, check=True).stdout
    assert "1 of 2 episodes failed; 2 agents off their goals" in out
    assert "| waits | 1 | 0 | 0 | 1 |" in out and "| oscillates | 0 | 0 | 1 | 1 |" in out
    assert "| jam | trade places | way blocked |\n|---|---|---|\n| 0 | 0 | 1 |" in out
    bad = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "none.h5")], capture_output=True, text=True)
    assert bad.returncode == 1 and "does not exist" in bad.stderr and "Traceback" not in bad.stderr
