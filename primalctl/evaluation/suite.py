"""PRIMAL's test grid (``--suite primal``), as its test script ran it (gsartoretti/PRIMAL, primal_testing.py).

Sides 10, 20, 40, 80, 160; obstacle densities 0, 0.1, 0.2, 0.3; teams 4, 8, ..., 1024. PRIMAL skipped
teams above 32 agents on side 10, above 128 on side 20 and above 512 on side 40 (the published plots have
exactly these rows). Step limits: 256, 384 from side 80, 512 from side 160 (``cells.step_limit``).
In 3D there is no published grid; primalctl uses the same densities and teams on sides 10, 20 and 40
(the 2D caps per side), because larger cubes with 1024 agents exceed what a laptop's memory allows.
"""

from __future__ import annotations

from dataclasses import dataclass

SUITES = ("primal",)
SIDES = {2: (10, 20, 40, 80, 160), 3: (10, 20, 40)}
DENSITIES = (0.0, 0.1, 0.2, 0.3)
TEAMS = tuple(4 * 2**k for k in range(9))  # 4 .. 1024
MAX_TEAM = {10: 32, 20: 128, 40: 512}  # sides not listed: up to 1024


@dataclass(frozen=True)
class SuiteCell:
    size: int
    density: float
    agents: int


def primal_suite(dim: int = 2, max_size: int | None = None, max_agents: int | None = None) -> list[SuiteCell]:
    """The grid's cells ordered by side, density, team; cut to sides <= max_size and teams <= max_agents."""
    cells = []
    for size in SIDES[dim]:
        if max_size is not None and size > max_size:
            continue
        for density in DENSITIES:
            for agents in TEAMS:
                if agents > MAX_TEAM.get(size, TEAMS[-1]) or (max_agents is not None and agents > max_agents):
                    continue
                cells.append(SuiteCell(size, density, agents))
    return cells
