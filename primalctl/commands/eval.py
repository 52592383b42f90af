"""``primalctl eval``: evaluate a team policy on worlds, beside the ODrM* expert and PRIMAL's published rates."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from primalctl.commands._common import console, err_console, progress_bar, reports_errors


def _run(spec, policy, out: Path):
    """The evaluation, cell by cell, resumable from OUT/.partial; a line per finished cell of a multi-cell run."""
    from primalctl.evaluation.journal import Journal
    from primalctl.evaluation.pipeline import evaluate, resumable_cells, run_fingerprint
    from primalctl.evaluation.report import cell_line

    journal = Journal(out, run_fingerprint(spec))
    ready = resumable_cells(spec, journal)
    if ready:
        console.print(f"resuming: {ready} of {len(spec.cells)} cells were finished by an earlier run of this "
                      f"evaluation ({journal.folder}); they are loaded, not run again")

    def on_cell(i: int, result, loaded: bool) -> None:
        if len(spec.cells) > 1:
            err_console.print(cell_line(i, len(spec.cells), result, loaded), highlight=False, soft_wrap=True)

    what = "evaluating episodes" + (f" and the {spec.baseline.name} baseline" if spec.baseline else "")
    with progress_bar(what, spec.work) as advance:
        result = evaluate(spec, policy, advance, journal, on_cell)
    return result, journal


def _write_outputs(result, out: Path, policy_name: str, save_paths: Path | None, animate: int) -> list[Path]:
    from primalctl.evaluation import report
    from primalctl.evaluation.plots import write_plots

    written = [report.write_json(result, out / "results.json"), report.write_csv(result, out / "results.csv"),
               report.write_episodes_csv(result, out / "episodes.csv"), *write_plots(result, out, policy_name)]
    if save_paths is not None:
        written.append(report.save_paths(result, save_paths, policy_name))
    if animate:
        from primalctl.evaluation.animate import write_animation

        written.append(write_animation(result.records[:animate], out / "animation.gif"))
    return written


@reports_errors
def eval_cmd(
    checkpoint: Annotated[Path | None, typer.Option(
        help="Checkpoint of a `train` run (default: the shipped model for --dim and --pred-step).")] = None,
    policy: Annotated[str, typer.Option(help="'model' (the trained policy) or 'shortest-path' (greedy baseline).")]
    = "model",
    dim: Annotated[int, typer.Option(help="World dimension: 2 or 3.")] = 2,
    pred_step: Annotated[int, typer.Option(help="PRIMALc prediction steps of the model (0: PRIMAL).")] = 0,
    heuristic: Annotated[bool, typer.Option(
        help="The shipped model trained with heuristic channels (not in PRIMAL; docs/results.md) instead of "
             "PRIMAL's observation; with --checkpoint, insist that it observes them.")] = False,
    size: Annotated[int | None, typer.Option(
        help="Side of generated worlds (default: a world fit for the team, said in one line).")] = None,
    density: Annotated[float | None, typer.Option(
        help="Obstacle density of generated worlds (default 0.1 with --size).")] = None,
    agents: Annotated[int | None, typer.Option(help="Team size (with --scen: its first K lines).")] = None,
    episodes: Annotated[int | None, typer.Option(
        help="Episodes per cell (default 10; with --data: all worlds; with --scen: 1).")] = None,
    seed: Annotated[int, typer.Option(help="Seed; world k of a cell is drawn from default_rng((seed, k)).")] = 0,
    max_steps: Annotated[int | None, typer.Option(
        help="Step limit (default PRIMAL's: 256, 384 from side 80, 512 from side 160).")] = None,
    data: Annotated[Path | None, typer.Option(help="Evaluate on the worlds of this dataset (.h5).")] = None,
    map_file: Annotated[Path | None, typer.Option("--map", help="MovingAI .map (or .3dmap) file.")] = None,
    scen: Annotated[Path | None, typer.Option(help="Its .scen file (first --agents lines).")] = None,
    suite: Annotated[str | None, typer.Option(help="'primal': PRIMAL's test grid, --episodes per cell.")] = None,
    suite_max_size: Annotated[int | None, typer.Option(help="Only suite cells with sides up to this.")] = None,
    suite_max_agents: Annotated[int | None, typer.Option(help="Only suite cells with teams up to this.")] = None,
    baseline: Annotated[str | None, typer.Option(help="'odrm': the ODrM* expert on the same instances.")] = None,
    baseline_time_limit: Annotated[float, typer.Option(help="Seconds per baseline search.")] = 10.0,
    baseline_inflation: Annotated[float, typer.Option(
        help="Baseline heuristic inflation (PRIMAL's plots used 10).")] = 2.0,
    save_paths: Annotated[Path | None, typer.Option(help="Write every episode's trajectories to this paths file.")]
    = None,
    animate: Annotated[int, typer.Option(help="Write DIR/animation.gif of the first K episodes.")] = 0,
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder for results and plots.")] = Path("eval-out"),
    device: Annotated[str, typer.Option(help="auto, cpu or cuda (for the model).")] = "auto",
    sample: Annotated[bool, typer.Option(help="Sample actions instead of greedy ones.")] = False,
    temperature: Annotated[float, typer.Option(
        help="With --sample: draw from softmax(logits / T); below 1 is closer to greedy.")] = 1.0,
    hold_goal: Annotated[int, typer.Option(
        help="Keep an agent on its goal unless an agent not yet on its goal is within this many cells (not in "
             "PRIMAL; 0: off; docs/evaluation.md).")] = 0,
    give_way: Annotated[int, typer.Option(
        help="Make an agent on its goal step off when a neighbour stuck for this many steps (no closer to its "
             "goal) would be closer in its cell (not in PRIMAL; 0: off; docs/evaluation.md).")] = 0,
    give_way_reach: Annotated[int, typer.Option(
        help="With --give-way: agents on their goals up to this many moves along the stuck agent's shortest path "
             "give way too (1: neighbours only).")] = 1,
    give_way_stay_off: Annotated[int, typer.Option(
        help="With --give-way: an agent that gave way may not step back into its cell for this many steps "
             "(0: off).")] = 0,
    detour: Annotated[int, typer.Option(
        help="Give an agent stuck this many steps (no closer to its goal) a shortest path around the agents on "
             "their goals in its way, shown in its heuristic channels (not in PRIMAL; needs --heuristic or a "
             "checkpoint with heuristic channels; 0: off; docs/evaluation.md).")] = 0,
    bf16: Annotated[bool, typer.Option(help="Run the network in bfloat16 (faster on CPUs with bf16 and on GPUs).")]
    = False,
    workers: Annotated[int, typer.Option(help="Episodes in parallel processes.")] = 1,
    collision_system: Annotated[str, typer.Option(
        help="Who gets a cell that several agents move into: block_both (nobody) or priority (the agent with "
             "the lowest index); docs/collision-model.md.")] = "block_both",
) -> None:
    """Evaluate a policy: success, episode length, sum of costs and more per cell of worlds.

    Writes a table, DIR/results.json (a list of cells), results.csv, episodes.csv and plots (success.png,
    episode_length.png); PRIMAL's published success appears beside the cells it covers. Each finished cell
    is kept in DIR/.partial until the end: rerun a killed evaluation with the same command to resume it.
    """
    from primalctl.core.collision import COLLISION_SYSTEMS
    from primalctl.evaluation.baseline import BaselineSpec
    from primalctl.evaluation.errors import EvaluationError
    from primalctl.evaluation.pipeline import EvalSpec
    from primalctl.evaluation.plan import plan_outputs, policy_for
    from primalctl.evaluation.report import results_table
    from primalctl.evaluation.sources import WorldRequest, build_cells

    if collision_system not in COLLISION_SYSTEMS:
        raise EvaluationError(f"--collision-system {collision_system!r} is not one of {', '.join(COLLISION_SYSTEMS)}")
    cells, note = build_cells(WorldRequest(dim, size, density, agents, episodes, seed, max_steps, data, map_file,
                                           scen, suite, suite_max_size, suite_max_agents))
    plan_outputs(out, save_paths, animate, workers)
    factory, built = policy_for(policy, cells, checkpoint, pred_step, device, sample, bf16, heuristic, temperature,
                                hold_goal, give_way, give_way_reach, give_way_stay_off, detour)
    if note:
        console.print(note)
    base = BaselineSpec(baseline, baseline_time_limit, baseline_inflation).check() if baseline else None
    keep = -1 if save_paths is not None else animate
    spec = EvalSpec(factory, built.name, cells, pred_step if policy == "model" else 0, workers, keep, base,
                    collision_system)
    result, journal = _run(spec, built, out)
    console.print(results_table(result, f"primalctl eval: {built.name}"))
    for path in _write_outputs(result, out, built.name, save_paths, animate):
        console.print(f"wrote {path}")
    journal.clear()
