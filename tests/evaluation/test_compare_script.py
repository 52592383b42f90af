"""benchmarks/suite/compare.py --base: a published grid's CSV stands in for its runs' folders, and a re-measured
run replaces its column and nothing else."""

import csv
import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parents[2] / "benchmarks" / "suite" / "compare.py"


def fake_run(folder: Path, cells: list[tuple[int, float, int, float]], baseline: float | None = None) -> Path:
    """An eval output folder with one cell per (side, density, agents, success), 10 episodes each."""
    folder.mkdir(parents=True)
    found, rows = [], []
    for side, density, agents, success in cells:
        cell = {"dim": 2, "shape": [side, side], "density": density, "agents": agents, "episodes": 10,
                "success_rate": success, "mean_soc_ratio": 1.1, "primal_published_success": 0.9}
        if baseline is not None:
            cell.update(baseline_success_rate=baseline, baseline_episodes=10, baseline_mean_soc_ratio=1.0)
        found.append(cell)
        world = f"2D {side}x{side} d={density:.2f} n={agents}"
        rows += [{"episode": k, "world": world, "success": k < 10 * success, "sum_of_costs": 50} for k in range(10)]
    (folder / "results.json").write_text(json.dumps(found))
    with open(folder / "episodes.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["episode", "world", "success", "sum_of_costs"])
        w.writeheader()
        w.writerows(rows)
    return folder


def compare(*args) -> subprocess.CompletedProcess:
    res = subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    return res


def test_a_rerun_replaces_its_column_and_keeps_the_others_and_odrm(tmp_path):
    cells = [(10, 0.0, 4, 1.0), (20, 0.2, 16, 0.5)]
    a = fake_run(tmp_path / "a", cells)
    old = fake_run(tmp_path / "old", [(s, d, n, 0.1) for s, d, n, _ in cells], baseline=0.8)
    compare("--run", f"A={a}", "--run", f"B={old}", "--csv", tmp_path / "grid.csv")
    new = fake_run(tmp_path / "new", [(10, 0.0, 4, 0.7)])  # re-measured on one cell, no baseline
    res = compare("--base", tmp_path / "grid.csv", "--run", f"B={new}", "--csv", tmp_path / "grid2.csv")
    rows = list(csv.DictReader(open(tmp_path / "grid2.csv")))
    assert [r["A_success"] for r in rows] == ["1.0", "0.5"]  # the base's run, untouched
    assert [r["B_success"] for r in rows] == ["0.7", ""]  # replaced: the new run's cell, nothing left of the old
    assert [r["odrm_success"] for r in rows] == ["0.8", "0.8"]  # ODrM* from the base where no run carries it
    assert "B: 0 of 1 published cells met, mean 70.0%" in res.stdout
    assert "A: 1 of 2 published cells met" in res.stdout
