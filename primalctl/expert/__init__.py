"""The ODrM* expert planner: native recursive M* with operator decomposition behind ``solve``."""

from primalctl.expert.planner import PLANNER_VERSION, solve, solve_world
from primalctl.expert.solution import STATUSES, Solution

__all__ = ["PLANNER_VERSION", "STATUSES", "Solution", "solve", "solve_world"]
