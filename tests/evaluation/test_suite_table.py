"""benchmarks/suite/table.py: the docs' suite tables, the target-cell count and the comparison with another model."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parents[2] / "benchmarks" / "suite" / "table.py"


def _cell(size, density, agents, success, published):
    return {"dim": 2, "size": size, "density": density, "agents": agents, "episodes": 20, "success_rate": success,
            "primal_published_success": published, "mean_on_goal_fraction": 1.0, "mean_episode_length": 30.0}


def _write(path: Path, cells) -> Path:
    path.write_text(json.dumps(cells))
    return path


def test_counts_target_cells_and_compares_with_another_model(tmp_path):
    new = _write(tmp_path / "new.json", [_cell(20, 0.0, 4, 1.0, 1.0), _cell(40, 0.1, 8, 0.5, 1.0),
                                         _cell(10, 0.0, 4, 0.6, 1.0)])
    old = _write(tmp_path / "old.json", [_cell(20, 0.0, 4, 0.5, 1.0), _cell(40, 0.1, 8, 0.5, 1.0),
                                         _cell(10, 0.0, 4, 0.9, 1.0)])
    out = subprocess.run([sys.executable, str(SCRIPT), str(new), "--versus", str(old), "--versus-label", "shipped"],
                         capture_output=True, text=True, check=True).stdout
    assert "| success | shipped | PRIMAL (published) |" in out
    assert "| 20 | 0.0 | 4 | 20 | 100% | 50% | 100% |" in out
    assert "published success: 1 of 2; mean success over them 75%" in out
    assert "target cells (2): mean success 75% against 50% (shipped); better in 1, worse in 0, equal in 1" in out
    assert "all shared cells (3): mean success 70% against 63% (shipped); better in 1, worse in 1, equal in 1" in out


def test_reads_results_csv_and_names_a_missing_file(tmp_path):
    rows = [_cell(20, 0.0, 4, 0.75, 1.0)]
    csv_path = tmp_path / "results.csv"
    csv_path.write_text(",".join(rows[0]) + "\n" + ",".join(str(v) for v in rows[0].values()) + "\n")
    out = subprocess.run([sys.executable, str(SCRIPT), str(csv_path)], capture_output=True, text=True, check=True)
    assert "| 20 | 0.0 | 4 | 20 | 75% | 100% |" in out.stdout
    res = subprocess.run([sys.executable, str(SCRIPT), str(tmp_path / "none.json")], capture_output=True, text=True)
    assert res.returncode != 0 and "none.json: no such file" in res.stderr and "Traceback" not in res.stderr


def test_writes_the_merged_cells_sorted_to_one_csv(tmp_path):
    import csv

    a = _write(tmp_path / "a.json", [_cell(40, 0.1, 8, 0.5, 1.0)])
    b = _write(tmp_path / "b.json", [_cell(20, 0.2, 4, 0.25, None), _cell(20, 0.0, 4, 1.0, 1.0)])
    out = tmp_path / "merged.csv"
    subprocess.run([sys.executable, str(SCRIPT), str(a), str(b), "--csv", str(out)], capture_output=True, text=True,
                   check=True)
    rows = list(csv.DictReader(out.open()))
    assert [(r["size"], r["density"], r["agents"]) for r in rows] == [("20", "0.0", "4"), ("20", "0.2", "4"),
                                                                      ("40", "0.1", "8")]
    assert rows[1]["success_rate"] == "0.25" and rows[1]["primal_published_success"] == ""
    again = subprocess.run([sys.executable, str(SCRIPT), str(out)], capture_output=True, text=True, check=True)
    assert "| 20 | 0.2 | 4 | 20 | 25% | - |" in again.stdout  # the CSV reads back as the table's input
