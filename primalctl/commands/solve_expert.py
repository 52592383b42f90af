"""``primalctl solve-expert``: ODrM* expert solutions for a dataset's worlds (or one MovingAI instance)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from primalctl.commands._common import console, err_console, fail, reports_errors


def _summary_table(summary, job) -> Table:
    from primalctl.expert.batch import median

    table = Table(title=f"solve-expert -> {summary.target}", show_header=False)
    table.add_row("worlds in job", str(summary.total))
    table.add_row("already had a result", str(summary.skipped))
    for status, n in summary.counts.items():
        table.add_row(status.replace("_", " "), str(n))
    if job.fallback != "none":
        table.add_row("  of them planned by LaCAM", f"{summary.fallback} (ODrM* out of time or memory)")
    table.add_row("median time per world", f"{median(summary.times):.3f} s" if summary.times else "-")
    table.add_row("total search time", f"{sum(summary.times):.2f} s")
    table.add_row("wall time", f"{summary.wall_time:.2f} s with {job.workers} worker(s)")
    table.add_row("inflation / time limit", f"{job.inflation} / {job.time_limit} s")
    return table


def _solve_instance(map_file: Path, scen: Path | None, agents: int | None, inflation: float, time_limit: float,
                    text: Path | None, seed: int) -> None:
    from primalctl.core.formats import load_world_from_files
    from primalctl.core.solution_text import write_solution_text
    from primalctl.expert import solve

    if agents is None:
        fail("--map needs --agents K (with --scen: its first K lines)")
    world = load_world_from_files(map_file, scen, agents=agents, rng=seed)
    sol = solve(world.obstacles, world.starts, world.goals, inflation=inflation, time_limit=time_limit)
    table = Table(title=f"solve-expert: {map_file.name}, {agents} agents", show_header=False)
    table.add_row("status", sol.status)
    table.add_row("sum of costs / makespan", f"{sol.sum_of_costs} / {sol.makespan}" if sol.solved else "-")
    table.add_row("nodes expanded", str(sol.nodes_expanded))
    table.add_row("time", f"{sol.wall_time:.3f} s")
    console.print(table)
    if text is not None and sol.solved:
        write_solution_text(text, world, sol.paths, map_file=map_file.name, solver=f"primalctl ODrM* w={inflation}",
                            comp_time_ms=sol.wall_time * 1e3)
        console.print(f"solution written to {text}")
    if not sol.solved:
        raise typer.Exit(1)


@reports_errors
def solve_expert(
    dataset: Annotated[Path | None, typer.Argument(help="Dataset made by gen-maps (.h5).")] = None,
    inflation: Annotated[float, typer.Option(help="Heuristic inflation w >= 1 (cost <= w x optimal).")] = 2.0,
    time_limit: Annotated[float, typer.Option(help="Seconds per world.")] = 10.0,
    workers: Annotated[int, typer.Option(help="Parallel searches (default: all cores).")] = 0,
    shard: Annotated[str | None, typer.Option(
        help="K/N: solve worlds with index % N == K into DATASET.shard-K-of-N.h5 (see `dataset merge`).")] = None,
    retry_failed: Annotated[bool, typer.Option(
        help="Solve again worlds whose stored result is not 'solved'.")] = False,
    memory_limit_mb: Annotated[int | None, typer.Option(
        help="Planner memory per search (MB); fails that search only.")] = None,
    text: Annotated[Path | None, typer.Option(
        help="Also write MovingAI-style text solutions: a file (with --map) or a folder (one file per world).")] = None,
    map_file: Annotated[Path | None, typer.Option("--map", help="Solve one MovingAI .map instance instead.")] = None,
    scen: Annotated[Path | None, typer.Option(help="Its .scen file (first --agents lines).")] = None,
    agents: Annotated[int | None, typer.Option(help="Agents taken from --scen (or placed at random).")] = None,
    seed: Annotated[int, typer.Option(help="Seed for random agents on --map without --scen.")] = 0,
    fallback: Annotated[str, typer.Option(
        help="'lacam': where ODrM* runs out of time or memory, plan with LaCAM (PIBT's preferences) refined by "
             "LNS, recorded as planner 'lacam' (crowded worlds); 'none': keep the timeout.")] = "none",
    fallback_nodes: Annotated[int, typer.Option(help="With --fallback lacam: configurations per world.")] = 2000,
    fallback_rounds: Annotated[int, typer.Option(help="With --fallback lacam: LNS rounds on its plan.")] = 1000,
) -> None:
    """Add ODrM* expert solutions to every world of a dataset; resumable after a kill (even SIGKILL).

    Results are journalled as each world finishes and folded into the dataset every 30 s and at the end;
    rerunning continues where it stopped and never solves a world twice.
    """
    if map_file is not None and fallback != "none":
        fail("--fallback plans a dataset's worlds; for one instance run `primalctl eval --map FILE --scen FILE "
             "--policy pibt --save-paths PATHS.h5`")
    if map_file is not None:
        return _solve_instance(map_file, scen, agents, inflation, time_limit, text, seed)
    if dataset is None:
        fail("give a dataset (primalctl solve-expert worlds.h5) or --map FILE.map --scen FILE.scen --agents K")
    from primalctl.expert.batch import SolveJob, parse_shard

    memory = memory_limit_mb * 2**20 if memory_limit_mb else None
    job = SolveJob(dataset, inflation, time_limit, memory, workers or os.cpu_count() or 1, parse_shard(shard),
                   retry_failed, fallback=fallback, fallback_nodes=fallback_nodes, fallback_rounds=fallback_rounds)
    problems = job._check()
    if problems:
        fail("; ".join(problems))
    summary = _run_with_progress(job)
    console.print(_summary_table(summary, job))
    if text is not None:
        n = _write_texts(job, text)
        console.print(f"{n} text solutions written to {text}/")


def _run_with_progress(job):
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    from primalctl.expert.batch import solve_dataset

    columns = [TextColumn("[bold]solving"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.fields[stats]}"),
               TimeElapsedColumn(), TextColumn("eta"), TimeRemainingColumn()]
    with Progress(*columns, console=err_console) as progress:
        task = progress.add_task("solve", total=None, stats="")

        def update(s) -> None:
            c = s.counts
            stats = f"solved {c['solved']} timeout {c['timeout']} failed {c['no_solution'] + c['memory']}"
            progress.update(task, total=s.total - s.skipped, completed=s.done, stats=stats)

        return solve_dataset(job, progress=update)


def _write_texts(job, folder: Path) -> int:
    from primalctl.core.dataset import Dataset
    from primalctl.core.solution_text import write_solution_text

    folder.mkdir(parents=True, exist_ok=True)
    count = 0
    with Dataset(job.dataset) as ds, Dataset(job.target) as sols:
        for i in sorted(sols.solution_indices()):
            rec = sols.solution(i)
            if rec.paths is None:
                continue
            write_solution_text(folder / f"{i:07d}.txt", ds.world(i), rec.paths, map_file=ds.world(i).name,
                                solver=f"primalctl ODrM* w={rec.attrs.get('inflation')}",
                                comp_time_ms=1e3 * rec.attrs.get("wall_time", 0.0))
            count += 1
    return count
