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

    gen-maps -> solve-expert (ODrM*) -> a 20-second train of a small PRIMAL network on the 2D worlds ->
    eval of that network and of the greedy shortest-path baseline -> export-airsim of a solved 3D world.
    """
    from primalctl.pipeline import DemoConfig, run_demo

    summary = run_demo(out, DemoConfig(seed=seed), log=lambda msg: console.print(f"[dim]{msg}[/]"))
    table = Table(title="demo: ODrM* expert, demo-trained PRIMAL and greedy baseline, one episode per world")
    for col in ("dataset", "world", "shape", "agents", "expert", "expert cost", "expert s", "PRIMAL (20 s)",
                "greedy", "greedy on goal"):
        table.add_column(col, justify="right")
    for r in summary.rows:
        model = "-" if r.model_success is None else (
            "solved" if r.model_success else f"failed ({r.model_on_goal:.0%} on goal)")
        table.add_row(r.dataset, str(r.index), "x".join(map(str, r.shape)), str(r.agents), r.expert_status,
                      str(r.expert_cost) if r.expert_cost >= 0 else "-", f"{r.expert_time:.3f}", model,
                      "solved" if r.success else "failed", f"{r.on_goal:.0%}")
    console.print(table)
    expert = sum(r.expert_status == "solved" for r in summary.rows)
    greedy = sum(r.success for r in summary.rows)
    console.print(f"expert solved {expert}/{len(summary.rows)} worlds, greedy baseline {greedy}/{len(summary.rows)}; "
                  f"outputs in {summary.out_dir}/" + (f", AirSim files in {summary.airsim_dir}/"
                                                       if summary.airsim_dir else ""))
