"""The result of one expert solve."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STATUSES = ("solved", "timeout", "no_solution", "memory")


@dataclass(frozen=True)
class Solution:
    """What ``solve`` returns: a status and, when solved, the joint paths and their costs.

    ``paths`` is an int64 array (T+1, N, D) of array indices from t = 0 (the starts) to the step where every
    agent stands on its goal for good; ``None`` unless ``status == "solved"``. ``sum_of_costs`` charges each
    agent 1 per step until its last arrival (``primalctl.core.paths.costs``); -1 unless solved.
    """

    status: str
    paths: np.ndarray | None
    sum_of_costs: int
    makespan: int
    nodes_expanded: int
    wall_time: float
    inflation: float
    planner_version: str

    @property
    def solved(self) -> bool:
        return self.status == "solved"
