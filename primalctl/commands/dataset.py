"""``primalctl dataset``: look into datasets and combine sharded expert solutions."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from primalctl.commands._common import console, reports_errors
from primalctl.tables import compact_table

dataset_app = typer.Typer(help="Inspect datasets and merge sharded solve-expert results.", no_args_is_help=True)


@dataset_app.command("merge")
@reports_errors
def merge(
    base: Annotated[Path, typer.Argument(help="The dataset the shards were solved from.")],
    shards: Annotated[list[Path], typer.Argument(help="Solution files written by solve-expert --shard K/N.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Merged dataset (new file, or BASE itself).")],
) -> None:
    """Combine the solutions of shard files into one dataset (a copy of BASE, or BASE in place)."""
    from primalctl.expert.batch import merge_solutions

    n = merge_solutions(base, shards, out)
    console.print(f"merged {n} solutions from {len(shards)} shard file(s) into {out}")


@dataset_app.command("info")
@reports_errors
def info(path: Annotated[Path, typer.Argument(help="A primalctl dataset (.h5).")]) -> None:
    """Summarise a dataset: worlds, sizes, agents, and expert solutions by status."""
    from collections import Counter

    from primalctl.core.dataset import Dataset

    with Dataset(path) as ds:
        shapes = Counter()
        for i in range(len(ds)):
            w = ds.world(i)
            shapes["x".join(map(str, w.shape)) + f", {w.num_agents} agents"] += 1
        statuses = Counter(ds.solution_status(i) for i in ds.solution_indices())
        table = compact_table(f"{path}: {len(ds)} worlds, schema {ds.attrs.get('schema_version')}",
                              ["worlds", "count"])
        for k, v in sorted(shapes.items()):
            table.add_row(k, str(v))
        for k, v in sorted(statuses.items()):
            table.add_row(f"expert: {k}", str(v))
        console.print(table)
