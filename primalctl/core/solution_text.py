"""Plain-text solutions in the format of the MovingAI-world tools (LaCAM's output, read by mapf-visualizer).

A header of ``key=value`` lines, then ``solution=`` and one line per timestep ``t:(x,y),(x,y),...`` with
x the column and y the row of each agent (2D); 3D worlds write (x,y,z) array indices.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from primalctl.core.paths import costs
from primalctl.core.world import World


def _xy(world: World, positions: np.ndarray) -> np.ndarray:
    return positions[:, ::-1] if world.dim == 2 else positions  # (row, col) -> (x=col, y=row)


def format_solution(world: World, paths: np.ndarray, *, map_file: str = "", solver: str = "",
                    comp_time_ms: float = 0.0) -> str:
    soc, makespan = costs(paths, world.goals)
    fmt = lambda pts: ",".join("(" + ",".join(str(int(c)) for c in p) + ")" for p in pts) + ","  # noqa: E731
    lines = [f"agents={world.num_agents}", f"map_file={map_file}", f"solver={solver}", "solved=1",
             f"soc={soc}", f"makespan={makespan}", f"comp_time={comp_time_ms:.0f}",
             f"starts={fmt(_xy(world, world.starts))}", f"goals={fmt(_xy(world, world.goals))}", "solution="]
    lines += [f"{t}:{fmt(_xy(world, p))}" for t, p in enumerate(paths)]
    return "\n".join(lines) + "\n"


def write_solution_text(path: str | Path, world: World, paths: np.ndarray, **meta) -> None:
    """Write atomically (temporary file, then rename)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(format_solution(world, paths, **meta))
    os.replace(tmp, path)


def parse_solution_text(text: str, dim: int = 2) -> np.ndarray:
    """Read the ``solution=`` block back into (T+1, N, D) array indices."""
    rows = []
    in_solution = False
    for line in text.splitlines():
        if line.startswith("solution="):
            in_solution = True
            continue
        if in_solution and ":" in line:
            body = line.split(":", 1)[1].strip().rstrip(",")
            pts = [tuple(int(v) for v in p.strip("()").split(",")) for p in body.split("),")]
            rows.append(pts)
    arr = np.array(rows, dtype=np.int64)
    return arr[:, :, ::-1] if dim == 2 else arr
