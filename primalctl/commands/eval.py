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

    out.mkdir(parents=True, exist_ok=True)  # only now that every check has passed: a refused run leaves nothing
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


def _write_outputs(result, out: Path, policy_name: str, save_paths: Path | None, animate: int,
                   plots: bool = True) -> list[Path]:
    from primalctl.evaluation import report

    written = [report.write_json(result, out / "results.json"), report.write_csv(result, out / "results.csv"),
               report.write_episodes_csv(result, out / "episodes.csv")]
    if plots:  # matplotlib's import and two figures: most of a small instance's command (docs/results.md, MovingAI)
        from primalctl.evaluation.plots import write_plots

        written += write_plots(result, out, policy_name)
    if save_paths is not None:
        written.append(report.save_paths(result, save_paths, policy_name))
    if animate:
        from primalctl.evaluation.animate import write_animation

        written.append(write_animation(result.records[:animate], out / "animation.gif"))
    return written


WORLDS, POLICY, INFERENCE, OUTPUT, RUN = "Worlds", "Policy", "Inference", "Output", "Run"


def _opt(help: str, panel: str, *names: str) -> typer.models.OptionInfo:
    return typer.Option(*names, help=help, rich_help_panel=panel, show_default=True)


@reports_errors
def eval_cmd(
    config: Annotated[Path | None, _opt("YAML of inference options, the keys of these panels' flags in snake case "
                                        "(policy, checkpoint, shield, lacam_nodes, ...); a flag given here "
                                        "overrides the file. Each run writes DIR/inference.yaml, which reruns "
                                        "it.", INFERENCE)] = None,
    policy: Annotated[str | None, _opt("'model' (a trained network), 'pibt' (PIBT: shortest-path preferences under "
                                       "the shield, no network) or 'shortest-path' (greedy steps, no shield). "
                                       "\\[default: model]", POLICY)] = None,
    checkpoint: Annotated[Path | None, _opt("Checkpoint of a `train` run; --dim, --pred-step, --heuristic and "
                                            "--view default to what it was trained with, and one given must agree. "
                                            "\\[default: the shipped model for --dim, --pred-step, --heuristic and "
                                            "--view]", POLICY)] = None,
    dim: Annotated[int | None, _opt("World dimension: 2 or 3. \\[default: the checkpoint's, else 2; --data and "
                                    "--map worlds have their own]", WORLDS)] = None,
    pred_step: Annotated[int | None, _opt("PRIMALc prediction steps of the model (0: PRIMAL). \\[default: the "
                                          "checkpoint's, else 0; 2 with --shield none]", POLICY)] = None,
    heuristic: Annotated[bool | None, _opt("The shipped model trained with heuristic channels (not in PRIMAL), or "
                                           "with --no-heuristic the one with PRIMAL's own observation. \\[default: "
                                           "the checkpoint's, else heuristic in 2D, PRIMAL's observation in 3D "
                                           "(heuristic with --shield none)]",
                                           POLICY, "--heuristic/--no-heuristic")] = None,
    view: Annotated[int | None, _opt("The shipped model with this view side (3D: 7, or the paper's 11 with "
                                     "--heuristic). \\[default: the checkpoint's, else 7 in 3D (11 with --shield "
                                     "none), 11 in 2D]",
                                     POLICY)] = None,
    shield: Annotated[str | None, _opt("How preferences become moves: 'pibt' (the collision shield, one step at a "
                                       "time), 'lacam' (a LaCAM search over whole plans with the same shield), or "
                                       "'none' (each agent's first choice, applied in index order: PRIMAL's test). "
                                       "\\[default: lacam; none for shortest-path]", INFERENCE)] = None,
    lacam_nodes: Annotated[int | None, _opt("With --shield lacam: configurations the search may generate per "
                                            "episode (one network evaluation each). \\[default: 2000 per 256 "
                                            "steps of the step limit, at least 2000; with --time-limit alone: no "
                                            "bound]", INFERENCE)] = None,
    time_limit: Annotated[float | None, _opt("With --shield lacam: seconds of wall time the search may take per "
                                             "episode, beside --lacam-nodes (it stops at whichever comes first; "
                                             "without a plan by then the episode is unsolved, as when the nodes run "
                                             "out). --lacam-refine's rounds are not bounded by it. \\[default: no "
                                             "clock]", INFERENCE)] = None,
    lacam_refine: Annotated[int | None, _opt("With --shield lacam: rounds of large neighbourhood search that shorten "
                                             "a plan found (each replans 8 agents around the others; 0: the first "
                                             "plan as found). \\[default: 1000]", INFERENCE)] = None,
    lacam_samples: Annotated[int | None, _opt("With --shield lacam: PIBT runs per configuration the search generates, "
                                              "each with its ties drawn anew, the one with the least sum of "
                                              "distances to the goals kept (LaCAM3's Monte-Carlo configuration "
                                              "generation; a network ranks each run). \\[default: 1]",
                                              INFERENCE)] = None,
    lacam_restart: Annotated[int | None, _opt("With --shield lacam: configurations of the search's first try; a try "
                                              "without a plan is followed by a fresh one from the start, twice as "
                                              "large, with PIBT's priorities drawn anew, while --lacam-nodes and "
                                              "--time-limit last (0: one search with the whole budget). \\[default: "
                                              "1000, at least the step limit]", INFERENCE)] = None,
    refine_time_limit: Annotated[float | None, _opt("With --shield lacam: seconds after which the refinement stops, "
                                                    "--lacam-refine's rounds done or not (an anytime budget: the "
                                                    "plan then depends on the machine's speed). \\[default: no "
                                                    "clock]", INFERENCE)] = None,
    guide_margin: Annotated[int | None, _opt("With a shield: each episode first lays a guide path per agent by space "
                                             "utilisation optimisation (Han and Yu 2022, as LaCAM3 steers PIBT): at "
                                             "most this many steps longer than its shortest path, meeting the "
                                             "others' paths as rarely as it can; on a cell of its path an agent "
                                             "prefers the path's next move (-1: no guide paths). \\[default: 5]",
                                             INFERENCE)] = None,
    score: Annotated[str | None, _opt("With a shield, which agents the network scores at each configuration: 'all', "
                                      "or 'contested' (those with another agent in view, or whose first move "
                                      "the shortest-path order and the guide path leave open; the others keep "
                                      "their last scores and recurrent state). \\[default: all]",
                                      INFERENCE)] = None,
    progress_rule: Annotated[str | None, _opt("With --shield lacam: a rule the search applies to every configuration "
                                              "it generates (primalctl/planning/rules/): 'deadlock', LaGAT's "
                                              "deadlock detection. \\[default: none]", INFERENCE)] = None,
    sample: Annotated[bool | None, _opt("--sample draws each agent's preference order from the policy; --greedy "
                                        "ranks by probability. \\[default: --sample under a shield, --greedy "
                                        "with --shield none]", INFERENCE, "--sample/--greedy")] = None,
    temperature: Annotated[float | None, _opt("With --sample: draw from softmax(logits / T); below 1 is closer to "
                                              "greedy. \\[default: 1]", INFERENCE)] = None,
    collision_system: Annotated[str | None, _opt("How the moves are applied: 'sequential' (PRIMAL's test protocol: "
                                                 "one agent at a time in index order), 'block_both' (all at once, a "
                                                 "cell several agents move into goes to nobody) or 'priority' (to "
                                                 "the lowest index). A shield's moves are valid under every one. "
                                                 "\\[default: sequential with --shield none, else block_both]",
                                                 INFERENCE)] = None,
    size: Annotated[int | None, _opt("Side of generated worlds. \\[default: a world fit for the team]", WORLDS)] = None,
    density: Annotated[float | None, _opt("Obstacle density of generated worlds. \\[default: 0.1 with --size]",
                                          WORLDS)] = None,
    agents: Annotated[int | None, _opt("Team size (with --scen: its first K lines).", WORLDS)] = None,
    episodes: Annotated[int | None, _opt("Episodes per cell. \\[default: 10; with --data: all worlds; with --scen: 1]",
                                         WORLDS)] = None,
    seed: Annotated[int, _opt("Seed; world k of a cell is drawn from default_rng((seed, k)).", WORLDS)] = 0,
    max_steps: Annotated[int | None, _opt("Step limit. \\[default: PRIMAL's, 256; 384 from side 80; 512 from side "
                                          "160; beyond, 1.6 times the longest path of the empty world, e.g. 1,607 "
                                          "at 500x500; on a --map, scaled by how much longer its longest shortest "
                                          "path is than the empty world's, e.g. 1,192 on maze-33x33]", WORLDS)] = None,
    data: Annotated[Path | None, _opt("Evaluate on the worlds of this dataset (.h5).", WORLDS)] = None,
    map_file: Annotated[Path | None, _opt("MovingAI .map (or .3dmap) file, or a shipped map's name.", WORLDS,
                                                   "--map")] = None,
    scen: Annotated[Path | None, _opt("Its .scen (3D: .3dscen) file, or a shipped scenario's name; "
                                                "first --agents lines.", WORLDS)] = None,
    suite: Annotated[str | None, _opt("'primal': PRIMAL's test grid, --episodes per cell.", WORLDS)] = None,
    suite_max_size: Annotated[int | None, _opt("Only suite cells with sides up to this.", WORLDS)] = None,
    suite_max_agents: Annotated[int | None, _opt("Only suite cells with teams up to this.", WORLDS)] = None,
    baseline: Annotated[str | None, _opt("'odrm': the ODrM* expert on the same instances.", POLICY)] = None,
    baseline_time_limit: Annotated[float, _opt("Seconds per baseline search.", POLICY)] = 10.0,
    baseline_inflation: Annotated[float, _opt("Baseline heuristic inflation (PRIMAL's plots used 10).", POLICY)] = 2.0,
    out: Annotated[Path, _opt("Folder for results and plots.", OUTPUT, "--out", "-o")] = Path("eval-out"),
    save_paths: Annotated[Path | None, _opt("Write every episode's trajectories to this paths file.", OUTPUT)] = None,
    animate: Annotated[int, _opt("Write DIR/animation.gif of the first K episodes.", OUTPUT)] = 0,
    plots: Annotated[bool, _opt("Write DIR/success.png and episode_length.png (--no-plots: skip them and "
                                "matplotlib, about a second per command).", OUTPUT, "--plots/--no-plots")] = True,
    device: Annotated[str | None, _opt("auto, cpu or cuda (for the model). \\[default: auto]", RUN)] = None,
    bf16: Annotated[bool | None, _opt("Run the network in bfloat16: about half the network's time "
                                      "where the device runs it natively (AVX-512 BF16 or AMX CPUs, recent GPUs). "
                                      "\\[default: on under a shield where the device runs it natively, else off]",
                                      RUN, "--bf16/--no-bf16")] = None,
    workers: Annotated[int, _opt("Episodes in parallel processes.", RUN)] = 1,
) -> None:
    """Evaluate a policy: success, episode length, sum of costs and more per cell of worlds.

    The defaults are the recommended inference: the shipped 2D model with heuristic channels (3D: the shipped
    3D PRIMAL with PRIMAL's observation; --heuristic: the one with heuristic channels), its preferences sampled,
    under the LaCAM shield (docs/evaluation.md; figures in docs/results.md).
    `--shield none` is PRIMAL's own test protocol (greedy actions, applied one agent at a time in index order),
    run by the shipped PRIMALc with heuristic channels (pred_step 2, goal distance capped at 1.5 view sides; in 3D
    the 11^3 view), the best decentralised model on validation worlds, unless --pred-step, --heuristic, --view or
    --checkpoint chooses another; `--policy pibt` is the shield without a network.

    Writes a table, DIR/results.json (a list of cells), results.csv, episodes.csv, inference.yaml (every inference
    option, which --config reads back) and plots (success.png, episode_length.png; --no-plots skips them); PRIMAL's
    published success appears beside the cells it covers. Each finished cell is kept in DIR/.partial until the end:
    rerun a killed evaluation with the same command to resume it.
    """
    from primalctl.core.collision import COLLISION_SYSTEMS
    from primalctl.evaluation.baseline import BaselineSpec
    from primalctl.evaluation.errors import EvaluationError
    from primalctl.evaluation.inference import Inference, options_from_yaml, write_yaml
    from primalctl.evaluation.pipeline import EvalSpec
    from primalctl.evaluation.plan import check_dimension, model_choice, plan_outputs, policy_for
    from primalctl.evaluation.report import results_table
    from primalctl.evaluation.sources import WorldRequest, build_cells

    given = dict(options_from_yaml(config)) if config is not None else {}
    flags = {"policy": policy, "checkpoint": checkpoint, "pred_step": pred_step, "heuristic": heuristic, "view": view,
             "shield": shield, "lacam_nodes": lacam_nodes, "time_limit": time_limit, "lacam_refine": lacam_refine,
             "lacam_samples": lacam_samples, "refine_time_limit": refine_time_limit, "lacam_restart": lacam_restart,
             "guide_margin": guide_margin, "score": score,
             "progress_rule": progress_rule, "sample": sample, "temperature": temperature, "device": device,
             "bf16": bf16}
    given.update({k: v for k, v in flags.items() if v is not None})  # the command line over the file
    policy, shield, checkpoint = given.get("policy", "model"), given.get("shield"), given.get("checkpoint")
    pred_step, heuristic, view = given.get("pred_step"), given.get("heuristic"), given.get("view")
    checkpoint = None if checkpoint is None else Path(checkpoint)
    dim = given.get("dim") if dim is None else dim  # the file's dimension where --dim is left out
    unshielded = shield == "none" or (shield is None and policy == "shortest-path")
    collision_system = collision_system or ("sequential" if unshielded else "block_both")
    if collision_system not in COLLISION_SYSTEMS:
        raise EvaluationError(f"--collision-system {collision_system!r} is not one of {', '.join(COLLISION_SYSTEMS)}")
    model = model_choice(policy, checkpoint, dim, pred_step, heuristic, view)  # a checkpoint fills in those unset
    cells, note = build_cells(WorldRequest(model.dim, size, density, agents, episodes, seed, max_steps, data,
                                           map_file, scen, suite, suite_max_size, suite_max_agents))
    check_dimension(cells, model)
    model = model.for_protocol(cells, unshielded)  # PRIMAL's test: the shipped model chosen for it
    plan_outputs(out, save_paths, animate, workers)
    inference = Inference(**{"device": "auto", **given, "policy": policy,  # dim: policy_for takes the worlds' one
                             "checkpoint": model.checkpoint,  # the one given, or chosen for PRIMAL's test
                             "pred_step": model.pred_step, "heuristic": model.heuristic, "view": model.view})
    factory, built = policy_for(inference, cells)  # the worlds' dimension; every option checked
    if note:
        console.print(note)
    base = BaselineSpec(baseline, baseline_time_limit, baseline_inflation).check() if baseline else None
    keep = -1 if save_paths is not None else animate
    spec = EvalSpec(factory, built.name, cells, model.pred_step if policy == "model" else 0, workers, keep, base,
                    collision_system)
    result, journal = _run(spec, built, out)
    console.print(results_table(result, f"primalctl eval: {built.name}"))
    no_plan = sum(c.summary.get("no_plan_episodes", 0) for c in result.cells)
    if no_plan:
        many = no_plan != 1
        console.print(f"{no_plan} episode{'s have' if many else ' has'} no plan under the collision model "
                      "(LaCAM generated every configuration reachable from the start; docs/collision-model.md): "
                      f"counted as {'failures' if many else 'a failure'}, ended at once (episodes.csv: no_plan)")
    for path in [write_yaml(factory, out / "inference.yaml"), *_write_outputs(result, out, built.name, save_paths,
                                                                             animate, plots)]:
        console.print(f"wrote {path}")
    journal.clear()
