"""benchmarks/suite/goal_hops.py: on-goal step-offs counted, and --hold-goal leaves none with nobody near."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).parents[2] / "benchmarks" / "suite" / "goal_hops.py"


def _run(*extra: str) -> dict:
    # a hot temperature, so that agents at home hop off often, with and without travellers near
    out = subprocess.run([sys.executable, str(SCRIPT), "--size", "10", "--density", "0.1", "--agents", "4",
                          "--episodes", "1", "--seed", "3", "--temperature", "3.0", *extra],
                         capture_output=True, text=True, check=True).stdout
    return json.loads(out)


def test_counts_are_consistent_and_hold_goal_leaves_only_steps_aside_near_travellers():
    free = _run()
    assert free["episodes"] == 1 and 0 <= free["successes"] <= 1
    assert free["on_goal_agent_steps"] > 0
    assert free["stepped_off"] > free["stepped_off_traveller_within_2"]  # some hops with nobody within 2 cells
    within = [free[f"stepped_off_traveller_within_{r}"] for r in (1, 2, 3)]
    assert within == sorted(within) and within[-1] <= free["stepped_off"] <= free["on_goal_agent_steps"]
    held = _run("--hold-goal", "2")
    assert "holding goals within 2" in held["policy"]
    # every step off the goal that is left had a traveller within 2 cells
    assert held["stepped_off"] == held["stepped_off_traveller_within_2"]
