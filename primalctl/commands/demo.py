"""``primalctl demo``: the whole pipeline end to end on a small built-in default."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from primalctl.commands._common import console, reports_errors


@reports_errors
def demo(
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the demo's outputs.")] = Path("demo-out"),
    seed: Annotated[int, typer.Option(help="Seed of the generated worlds.")] = 0,
) -> None:
    """Run the pipeline on small 2D and 3D worlds and print a summary.

    Generates datasets (gen-maps) and runs one episode per world with the greedy shortest-path baseline.
    """
    from primalctl.pipeline import DemoConfig, run_demo

    summary = run_demo(out, DemoConfig(seed=seed), log=lambda msg: console.print(f"[dim]{msg}[/]"))
    table = Table(title="demo: one episode per world, greedy shortest-path baseline")
    for col in ("dataset", "world", "shape", "agents", "success", "steps", "on goal", "collisions", "sum of costs"):
        table.add_column(col, justify="right")
    for r in summary.rows:
        table.add_row(r.dataset, str(r.index), "x".join(map(str, r.shape)), str(r.agents),
                      "yes" if r.success else "no", str(r.steps), f"{r.on_goal:.0%}", str(r.collisions),
                      str(r.sum_of_costs) if r.success else "-")
    console.print(table)
    wins = sum(r.success for r in summary.rows)
    console.print(f"{wins}/{len(summary.rows)} episodes solved; datasets in {summary.out_dir}/")
