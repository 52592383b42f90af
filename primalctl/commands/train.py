"""``primalctl train``: train PRIMAL (pred_step 0) or PRIMALc (pred_step N) in 2D or 3D."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.live import Live
from rich.table import Table

from primalctl.commands._common import console, fail, reports_errors


def _config_file(config: Path | None, dim: int | None, pred_step: int | None, data: Path | None
                 ) -> tuple[Path | None, str]:
    """The config to start from and a line saying what it is: --config (a file, or a recipe's name); without it,
    the recipe of the shipped model for --dim and --pred-step; with --data and no --config, PRIMAL's own
    recipe (imitation replayed from the dataset's demonstrations)."""
    from primalctl.shipped import RECIPES_DIR, default_recipe, recipe_names

    if config is not None:
        if config.is_file() or config.suffix in (".yaml", ".yml") or "/" in str(config):
            return config, f"config: {config}"
        if str(config) in recipe_names():
            return RECIPES_DIR / f"{config}.yaml", f"recipe: {config} (primalctl/models/recipes/{config}.yaml)"
        fail(f"--config {config}: no such file, nor a recipe; give a YAML file or one of {', '.join(recipe_names())}")
    if data is not None:
        return None, "recipe: PRIMAL's own, imitation replayed from --data (--config NAME or FILE for another)"
    recipe = default_recipe(dim or 2, pred_step or 0)
    if recipe is None:  # an unknown dimension: the config's own check names the problem
        return None, "recipe: PRIMAL's own"
    return recipe.path, (f"recipe: {recipe.name}, the first leg of the shipped {recipe.model}'s ({recipe.full} in "
                         f"all; --config primal for PRIMAL's own recipe)")


def _config(config: Path | None, overrides: dict):
    from primalctl.config import load_config, load_yaml, replace, to_dict
    from primalctl.models.config import TrainConfig

    base = load_yaml(TrainConfig, config) if config else TrainConfig()
    data = to_dict(base)
    for key, value in overrides.items():
        if value is None:
            continue
        node = data
        *parents, leaf = key.split(".")
        for p in parents:
            node = node[p]
        node[leaf] = value
    return replace(load_config(TrainConfig, data))


def _fmt(value: float, spec: str) -> str:
    return "-" if value != value else format(value, spec)  # nan (nothing measured yet) -> "-"


def _view(row: dict) -> Table:
    t = Table(title="primalctl train", show_header=False, min_width=60)
    t.add_row("updates / episodes",
              f"{row['update']} / {row['episodes']} (RL {row['rl_episodes']}, IL {row['il_episodes']})")
    t.add_row("agent-steps", f"{row['samples']:,} ({row['samples_per_s']:,.0f}/s)")
    if row.get("expert_cut_episodes"):
        t.add_row("DAgger episodes cut short (no expert plan in time)", f"{row['expert_cut_episodes']}")
    t.add_row("reward per agent (policy-acted, last 100)", _fmt(row["rl_reward"], ".2f"))
    t.add_row("success rate (policy-acted, last 100)", _fmt(row["success_rate"], ".0%"))
    t.add_row("imitation loss", _fmt(row["loss_imitation"], ".3f"))
    t.add_row("value / valid / blocking loss",
              f"{row['loss_value']:.3f} / {row['loss_valid']:.3f} / {row['loss_blocking']:.3f}")
    t.add_row("learning rate", f"{row['lr']:.2e}")
    t.add_row("elapsed", f"{row['elapsed_s']:.0f} s")
    return t


LOG_EVERY_S = 60.0
WHAT, BUDGET, RUN = "What to train", "Budget", "Run"


def _opt(help: str, panel: str, *names: str) -> typer.models.OptionInfo:
    return typer.Option(*names, help=help, rich_help_panel=panel, show_default=True)


def _line(row: dict) -> str:
    return (f"{row['elapsed_s']:.0f} s: update {row['update']}, {row['episodes']} episodes, "
            f"{row['samples']:,} agent-steps ({row['samples_per_s']:,.0f}/s), "
            f"success {_fmt(row['success_rate'], '.0%')}, imitation loss {_fmt(row['loss_imitation'], '.3f')}, "
            f"reward {_fmt(row['rl_reward'], '.2f')}"
            + (f", {row['expert_cut_episodes']} DAgger episodes cut short" if row.get("expert_cut_episodes") else ""))


def _log_lines(every_s: float):
    """An on_update that prints ``_line`` for the first update and then at most once per ``every_s``."""
    last = [-every_s]

    def on_update(row: dict) -> None:
        if row["elapsed_s"] - last[0] >= every_s:
            last[0] = row["elapsed_s"]
            console.print(_line(row), highlight=False, soft_wrap=True)

    return on_update


@reports_errors
def train(
    dim: Annotated[int | None, _opt("2 or 3. \\[default: 2, or the --config's]", WHAT)] = None,
    pred_step: Annotated[int | None, _opt("PRIMALc prediction steps (0 = plain PRIMAL). \\[default: 0, or the "
                                          "--config's]", WHAT)] = None,
    preset: Annotated[str | None, _opt("Network size: small (CPU-friendly) or paper. \\[default: small, or the "
                                       "--config's]", WHAT)] = None,
    config: Annotated[Path | None, _opt("YAML config (docs/training.md), or a recipe's name (primalctl/models/recipes/:"
                                        " 'primal' is PRIMAL's own); flags override it. \\[default: the recipe of "
                                        "the shipped model for --dim and --pred-step; with --data, PRIMAL's]",
                                        WHAT)] = None,
    data: Annotated[Path | None, _opt("Dataset with worlds and expert solutions (solve-expert). \\[default: "
                                      "worlds generated on the fly, PRIMAL's distribution]", WHAT)] = None,
    init: Annotated[Path | None, _opt("Start from this checkpoint's weights (fine-tuning); fresh optimizer and "
                                      "counters. \\[default: random weights]", WHAT)] = None,
    minutes: Annotated[float | None, _opt("Budget: minutes of this run. \\[default: 30 unless --episodes or "
                                          "--steps is given]", BUDGET)] = None,
    episodes: Annotated[int | None, _opt("Budget: total episodes. \\[default: no limit]", BUDGET)] = None,
    steps: Annotated[int | None, _opt("Budget: total agent-steps. \\[default: no limit]", BUDGET)] = None,
    out: Annotated[Path | None, _opt("Run folder. \\[default: runs/train-<dim>d-p<N>]", RUN, "--out", "-o")] = None,
    resume: Annotated[Path | None, _opt("Continue the run in this folder from its checkpoint. \\[default: a new "
                                        "run]", RUN)] = None,
    device: Annotated[str, _opt("auto, cpu or cuda.", RUN)] = "auto",
    workers: Annotated[int | None, _opt("Environments stepped together per process. \\[default: 4, or the "
                                        "--config's]", RUN)] = None,
    seed: Annotated[int | None, _opt("Seed. \\[default: 0, or the --config's]", RUN)] = None,
) -> None:
    """Train PRIMAL / PRIMALc with A2C and imitation of the ODrM* expert; writes RUN/checkpoint.pt.

    Checkpoints are written atomically every few minutes, at the end and on Ctrl-C; --resume RUN continues.
    Under `torchrun --nproc-per-node K` the same command trains data-parallel over K processes.
    """
    from primalctl.models.trainer import Budget, Trainer

    if resume is not None:
        if any(v is not None for v in (dim, pred_step, preset, config, data, init)):
            fail("--resume continues a run with its saved config; "
                 "drop --dim/--pred-step/--preset/--config/--data/--init")
        trainer = Trainer(None, resume, device=device, resume=True)  # type: ignore[arg-type]
        run_dir = resume
    else:
        config, origin = _config_file(config, dim, pred_step, data)
        cfg = _config(config, {"dim": dim, "pred_step": pred_step, "model.preset": preset, "workers": workers,
                               "seed": seed, "data": str(data) if data else None,
                               "init": str(init) if init else None})
        run_dir = out or Path("runs") / f"train-{cfg.dim}d-p{cfg.pred_step}"
        if (run_dir / "checkpoint.pt").exists():
            fail(f"{run_dir} already holds a run; continue it with --resume {run_dir} or choose another --out")
        trainer = Trainer(cfg, run_dir, device=device)
    budget = Budget(episodes, steps, minutes if minutes is not None or episodes or steps else 30.0)
    c = trainer.cfg
    console.print(f"training {'PRIMALc' if c.pred_step else 'PRIMAL'} {c.dim}D, pred_step {c.pred_step}, "
                  f"preset {c.model.preset}, {c.workers} workers, device {trainer.device}; run folder {run_dir}/")
    if resume is None:
        console.print(origin)
    console.print(f"worlds: {c.describe_worlds()}")
    if c.data:
        planners = trainer.collector.source.planners
        console.print(f"demonstrations: {sum(planners.values())} ("
                      f"{', '.join(f'{n} by {p}' for p, n in sorted(planners.items())) or 'none solved'})")
        if trainer.collector.source.unsolvable:
            console.print(f"left out: {trainer.collector.source.unsolvable} worlds with no solution")
    if console.is_terminal:
        with Live(console=console, auto_refresh=False, transient=False) as live:
            state = trainer.train(budget, on_update=lambda row: live.update(_view(row), refresh=True))
    else:  # a log file: a plain line a minute instead of a live table nobody sees
        state = trainer.train(budget, on_update=_log_lines(LOG_EVERY_S))
    verb = "interrupted" if state.interrupted else "finished"
    cut = state.counters.get("expert_cut_episodes", 0)
    cut_note = f" ({cut} DAgger episodes cut short: no expert plan within expert_time_limit)" if cut else ""
    console.print(f"{verb}: {state.counters['episodes']} episodes{cut_note}, {state.counters['samples']:,} "
                  f"agent-steps; checkpoint {run_dir / 'checkpoint.pt'}, curves {run_dir / 'curves.png'}")
    if state.interrupted:
        raise typer.Exit(130)
