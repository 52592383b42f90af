"""``primalctl demo``: the whole pipeline end to end on a small built-in default."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from primalctl.commands._common import console, reports_errors
from primalctl.tables import compact_table


def _solved(rows, dim: int, ok) -> str:
    mine = [r for r in rows if r.dim == dim]
    return f"{sum(bool(ok(r)) for r in mine)}/{len(mine)}" if mine else "-"


def _cost_ratio(rows, dim: int, cost) -> str:
    """Mean sum of costs against the expert's, over the worlds both solved."""
    pairs = [(cost(r), r.expert_cost) for r in rows if r.dim == dim and cost(r) > 0 and r.expert_cost > 0]
    return f"{sum(a / b for a, b in pairs) / len(pairs):.2f}" if pairs else "-"


def summary_table(summary) -> Table:
    """One row per policy, solved worlds and sum of costs against the expert's per dimension: 80 columns."""
    rows = summary.rows
    table = compact_table("demo: the same worlds for every policy, one episode each",
                          ["policy", "2D\nsolved", "2D SoC\n/expert", "3D\nsolved", "3D SoC\n/expert"])
    lines = [("ODrM* expert", lambda r: r.expert_status == "solved", lambda r: r.expert_cost),
             ("shipped models, LaCAM shield", lambda r: r.shipped_success, lambda r: r.shipped_cost),
             ("shortest-path baseline", lambda r: r.success, lambda r: r.sum_of_costs if r.success else -1)]
    for name, ok, cost in lines:
        table.add_row(name, _solved(rows, 2, ok), _cost_ratio(rows, 2, cost), _solved(rows, 3, ok),
                      _cost_ratio(rows, 3, cost))
    trained = [r for r in rows if r.model_success is not None]
    table.add_row("PRIMAL trained in the demo", f"{sum(bool(r.model_success) for r in trained)}/{len(trained)}",
                  "-", "-", "-")
    return table


def summary_line(summary) -> str:
    """What happened, in one line: the shipped model beside the expert and the baseline, where the outputs are."""
    rows, n = summary.rows, len(summary.rows)
    trained = [r for r in rows if r.model_success is not None]
    line = (f"shipped model solved {sum(r.shipped_success for r in rows)}/{n} worlds, expert "
            f"{sum(r.expert_status == 'solved' for r in rows)}/{n}, baseline {sum(r.success for r in rows)}/{n}; "
            f"the 20-second training run {sum(bool(r.model_success) for r in trained)}/{len(trained)} "
            f"(a short run: it shows the pipeline, not a result); outputs in {summary.out_dir}/")
    if summary.animation:
        line += f", animation {summary.animation}"
    return line


@reports_errors
def demo(
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for the demo's outputs.")] = Path("demo-out"),
    seed: Annotated[int, typer.Option(help="Seed of the generated worlds.")] = 0,
) -> None:
    """Run the pipeline on small 2D and 3D worlds and print a summary.

    gen-maps -> solve-expert (ODrM*) -> a 20-second train of a small PRIMAL network on the 2D worlds ->
    eval of the shipped models (eval's default inference), that network and the greedy shortest-path
    baseline on every world, an animation of one episode -> export-airsim of a solved 3D world. The
    per-world figures go to OUT/demo-worlds.csv.
    """
    from primalctl.pipeline import DemoConfig, run_demo

    summary = run_demo(out, DemoConfig(seed=seed), log=lambda msg: console.print(f"[dim]{msg}[/]"))
    console.print(summary_table(summary))
    console.print(summary_line(summary), highlight=False)
