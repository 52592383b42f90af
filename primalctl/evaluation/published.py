"""PRIMAL's published success rates (``primalctl/data/primal_published_success.csv``, source in its README)."""

from __future__ import annotations

import csv
from functools import lru_cache
from pathlib import Path

from primalctl.evaluation.cells import Cell

CSV_PATH = Path(__file__).resolve().parent.parent / "data" / "primal_published_success.csv"


@lru_cache(maxsize=1)
def published_table() -> dict[tuple[int, float, int], float]:
    """(world side, obstacle density, agents) -> success rate in [0, 1]."""
    with open(CSV_PATH, newline="") as fh:
        return {
            (int(row["world_size"]), round(float(row["obstacle_density"]), 2), int(row["agents"])):
                float(row["primal_success_percent"]) / 100.0
            for row in csv.DictReader(fh)
        }


def published_success(cell: Cell) -> float | None:
    """PRIMAL's published success for a 2D random-world cell of its test grid; None when not covered."""
    if cell.dim != 2 or cell.source != "random" or cell.size is None:
        return None
    return published_table().get((cell.size, round(cell.density, 2), cell.agents))
