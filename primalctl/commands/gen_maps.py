"""``primalctl gen-maps``: generate 2D/3D worlds (or place agents on a map) into an HDF5 dataset."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from primalctl.commands._common import console, progress_bar, reports_errors
from primalctl.config import load_config
from primalctl.core.worldgen import GenSpec, write_worlds


@reports_errors
def gen_maps(
    out: Annotated[Path, typer.Option("--out", "-o", help="Dataset to create or append to (.h5).")] = Path("worlds.h5"),
    dim: Annotated[int, typer.Option(help="World dimension: 2 (4-connected) or 3 (6-connected).")] = 2,
    size: Annotated[int, typer.Option(help="Side of the square/cubic world, in cells.")] = 32,
    density: Annotated[float, typer.Option(help="Fraction of cells that are obstacles, in [0, 1).")] = 0.2,
    distribution: Annotated[str, typer.Option(
        help="'uniform' (--size, --density) or 'primal': PRIMAL's training distribution "
        "(side 10/40/70 with p 0.5/0.25/0.25, density triangular on [0, 0.5], mode 0.33).")] = "uniform",
    agents: Annotated[int, typer.Option(help="Agents per world.")] = 16,
    count: Annotated[int | None, typer.Option(
        help="Number of worlds to generate (default 10; 1 with --scen).")] = None,
    seed: Annotated[int, typer.Option(help="Seed; world k is drawn from numpy default_rng((seed, k)).")] = 0,
    map_file: Annotated[Path | None, typer.Option(
        "--map", help="MovingAI .map or .3dmap file (or a shipped map's name) to place agents on.")] = None,
    scen: Annotated[Path | None, typer.Option(
        help="MovingAI .scen file: its first --agents lines are the agents.")] = None,
) -> None:
    """Generate worlds with agents, starts and goals into an HDF5 dataset (appends if it exists).

    Every goal lies in its start's connected region. The same seed gives identical world data.
    """
    spec = load_config(GenSpec, {
        "dim": dim, "size": size, "density": density, "distribution": distribution, "agents": agents,
        "map_path": str(map_file) if map_file else None, "scen_path": str(scen) if scen else None,
    })
    count = count if count is not None else (1 if scen else 10)
    with progress_bar("generating worlds", count) as advance:
        summary = write_worlds(spec, count, seed, out, progress=advance)
    table = Table(title=f"gen-maps -> {summary.path}", show_header=False)
    last = summary.first_index + summary.count - 1
    table.add_row("worlds written", f"{summary.count} (indices {summary.first_index}..{last})")
    table.add_row("worlds in dataset", str(summary.total_worlds))
    table.add_row("dimension", f"{summary.dims}D")
    table.add_row("agents per world", str(summary.agents))
    table.add_row("mean obstacle density", f"{summary.mean_density:.3f}")
    table.add_row("source", spec.map_path or spec.distribution)
    console.print(table)
