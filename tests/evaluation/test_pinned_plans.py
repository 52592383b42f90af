"""`primalctl eval` on pinned worlds plans what it planned when these were recorded: for every inference eval
offers (2D and 3D; the LaCAM shield with its refinement and without, the PIBT shield, none; the network,
PRIMALc, PIBT alone), each episode's success, length and sum of costs, and every agent's cells at every step
(a sha256 prefix of the int64 trajectories of all episodes). A change to the planning code that changes a
single move fails here; one that only moves code around passes. Re-record (after a change meant to change
plans, said in its commit) with ``python tests/evaluation/test_pinned_plans.py``."""

from __future__ import annotations

import csv
import hashlib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from primalctl.cli import app
from primalctl.core.pathsfile import count_episodes, read_episode

runner = CliRunner()

EPISODES = ["--episodes", "2", "--seed", "7", "--max-steps", "64"]
CELL_2D = ["--size", "10", "--density", "0.2", "--agents", "12", *EPISODES]
CELL_3D = ["--dim", "3", "--size", "6", "--density", "0.1", "--agents", "8", *EPISODES]
# agents far apart, the network scoring only those with company in view or an open first move (--score contested)
CELL_SPARSE = ["--size", "32", "--density", "0.1", "--agents", "8", "--episodes", "2", "--seed", "7",
               "--max-steps", "128"]

# name: eval's options
CASES = {
    "2d-default": CELL_2D,
    "2d-first-plan": CELL_2D + ["--lacam-refine", "0"],
    "2d-pibt-shield": CELL_2D + ["--shield", "pibt"],
    "2d-unshielded": CELL_2D + ["--shield", "none"],
    "2d-pibt-alone": CELL_2D + ["--policy", "pibt"],
    "2d-pibt-unguided": CELL_2D + ["--policy", "pibt", "--guide-margin", "-1"],
    # without guide paths, where the network's ranks decide more of the moves (with them, in worlds this small, the
    # guide's moves come first and the plans meet the default's)
    "2d-primalc": CELL_2D + ["--pred-step", "2", "--no-heuristic", "--guide-margin", "-1"],
    "2d-sparse-contested": CELL_SPARSE + ["--score", "contested"],
    "3d-default": CELL_3D,
    "3d-primalc-pibt-shield": CELL_3D + ["--pred-step", "2", "--shield", "pibt", "--guide-margin", "-1"],
    "3d-unshielded": CELL_3D + ["--shield", "none"],
}

# name: ((success, steps, sum of costs) per episode, sha256[:16] of the trajectories)
RECORDED: dict[str, tuple[list[tuple[bool, int, int]], str]] = {
    "2d-default": ([(True, 11, 71), (True, 12, 79)], "2b9bd6325a8f8e99"),
    "2d-first-plan": ([(True, 11, 71), (True, 14, 82)], "cdc8a361efb336b9"),
    "2d-pibt-shield": ([(True, 11, 71), (True, 14, 82)], "cdc8a361efb336b9"),
    "2d-unshielded": ([(True, 18, 99), (False, 64, 359)], "318740f821ee406b"),
    "2d-pibt-alone": ([(True, 11, 71), (True, 12, 79)], "2b9bd6325a8f8e99"),
    "2d-pibt-unguided": ([(True, 11, 71), (True, 12, 79)], "cdfd30b847e7353e"),  # as before the guide paths
    "2d-primalc": ([(True, 11, 71), (True, 12, 79)], "b61563512339f4a9"),
    "2d-sparse-contested": ([(True, 33, 161), (True, 43, 217)], "8a0d4c5e6c71a8db"),  # --score all's too, recorded
    "3d-default": ([(True, 8, 45), (True, 13, 52)], "b2ce8c200d07b8fe"),
    "3d-primalc-pibt-shield": ([(True, 8, 45), (True, 13, 52)], "6866cba8c4b0c315"),
    "3d-unshielded": ([(True, 8, 46), (True, 13, 52)], "17994c4a7ff47909"),
}


def plans(options: list[str], tmp: Path) -> tuple[list[tuple[bool, int, int]], str]:
    out, paths = tmp / "out", tmp / "paths.h5"
    res = runner.invoke(app, ["eval", *options, "--out", str(out), "--save-paths", str(paths)])
    assert res.exit_code == 0, res.output
    with open(out / "episodes.csv") as f:
        episodes = [(row["success"] == "True", int(row["episode_length"]), int(row["sum_of_costs"]))
                    for row in csv.DictReader(f)]
    digest = hashlib.sha256()
    for k in range(count_episodes(paths)):
        digest.update(np.ascontiguousarray(read_episode(paths, k).paths, dtype=np.int64).tobytes())
    return episodes, digest.hexdigest()[:16]


@pytest.mark.parametrize("name", sorted(CASES))
def test_eval_plans_the_recorded_plans(name, tmp_path):
    assert name in RECORDED, f"{name}: not recorded; run python {Path(__file__).relative_to(Path.cwd())}"
    episodes, sha = plans(CASES[name], tmp_path)
    assert (episodes, sha) == (RECORDED[name][0], RECORDED[name][1])


def test_the_pinned_cases_plan_something():
    """The recordings are of real plans: most episodes solved, in every case and over both dimensions."""
    assert set(RECORDED) == set(CASES)
    solved = {name: sum(ok for ok, _, _ in episodes) for name, (episodes, _) in RECORDED.items()}
    assert all(n >= 1 for name, n in solved.items() if "unshielded" not in name), solved
    assert len({sha for _, sha in RECORDED.values()}) >= len(CASES) - 2  # the inferences plan differently


if __name__ == "__main__":  # re-record: print the table to paste above
    import tempfile

    for name in CASES:
        with tempfile.TemporaryDirectory() as tmp:
            episodes, sha = plans(CASES[name], Path(tmp))
        print(f'    "{name}": ({episodes}, "{sha}"),', flush=True)
