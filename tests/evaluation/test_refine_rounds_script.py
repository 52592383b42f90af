"""benchmarks/refine_rounds.py: one LaCAM plan per world, refined with each budget; costs never rise with more."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]
SCRIPT = ROOT / "benchmarks" / "refine_rounds.py"


@pytest.mark.skipif(not SCRIPT.is_file(), reason="benchmarks/ is not in this checkout")
def test_budgets_on_the_same_plans(tmp_path):
    out = tmp_path / "refine.csv"
    done = subprocess.run([sys.executable, str(SCRIPT), "--policy", "pibt", "--cell", "10,0.3,12", "--episodes", "3",
                           "--seed", "4", "--rounds", "0", "20", "200", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = list(csv.DictReader(out.open()))
    worlds = {r["world"] for r in rows}
    assert worlds and len(rows) == 3 * len(worlds)
    for world in worlds:
        mine = [r for r in rows if r["world"] == world]
        soc = [int(r["sum_of_costs"]) for r in mine]
        # the same first plan for every budget; a longer run continues a shorter one, so it ends no higher
        assert {int(r["first_plan"]) for r in mine} == {soc[0]}
        assert soc[0] >= soc[1] >= soc[2] >= int(mine[0]["lower_bound"])
    assert "SoC / LB" in done.stdout
