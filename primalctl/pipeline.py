"""The end-to-end demonstration behind ``primalctl demo`` (and the README's first command).

It generates a 2D and a 3D dataset (gen-maps), solves every world with the ODrM* expert (solve-expert),
trains a small PRIMAL network on the 2D dataset for a few seconds (train: far too short to learn much; it
shows the pipeline, not a result), evaluates the shipped model with the default inference (``eval``'s:
its preferences under the LaCAM shield), the short-trained network and the greedy shortest-path baseline on
every world (eval), animates the shipped model's first 2D episode, and exports the first solved 3D world to
AirSim files (export-airsim).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from primalctl.core.dataset import Dataset
from primalctl.core.worldgen import GenSpec, write_worlds


@dataclass(frozen=True)
class DemoConfig:
    seed: int = 0
    worlds: int = 4
    size_2d: int = 16
    size_3d: int = 10
    density_2d: float = 0.2
    density_3d: float = 0.1
    agents: int = 8
    max_steps: int = 128
    expert_time_limit: float = 5.0
    train_seconds: float = 20.0


@dataclass
class DemoRow:
    dataset: str
    index: int
    dim: int
    shape: tuple[int, ...]
    agents: int
    success: bool
    steps: int
    on_goal: float
    collisions: int
    sum_of_costs: int
    expert_status: str = ""
    expert_cost: int = -1
    expert_time: float = 0.0
    model_success: bool | None = None  # the demo-trained network (2D worlds only)
    model_on_goal: float | None = None
    shipped_success: bool = False  # the shipped model of the world's dimension, eval's default inference
    shipped_cost: int = -1
    shipped_on_goal: float = 0.0

    @property
    def label(self) -> str:
        return f"{self.dim}D {'x'.join(map(str, self.shape))} #{self.index}"


@dataclass
class DemoSummary:
    out_dir: Path
    datasets: list[Path] = field(default_factory=list)
    rows: list[DemoRow] = field(default_factory=list)
    airsim_dir: Path | None = None
    run_dir: Path | None = None
    shipped: dict[int, str] = field(default_factory=dict)  # dim -> the shipped policy's name
    animation: Path | None = None
    details: Path | None = None


def _episodes(name: str, path: Path, cfg: DemoConfig) -> list[DemoRow]:
    from primalctl.evaluation.policy import ShortestPathBaseline
    from primalctl.evaluation.runner import run_episode

    rows = []
    with Dataset(path) as ds:
        for rec in ds:
            res = run_episode(ShortestPathBaseline(), rec.world, cfg.max_steps)
            sol = ds.solution(rec.index)
            rows.append(DemoRow(name, rec.index, rec.world.dim, rec.world.shape, rec.world.num_agents, res.success,
                                res.steps, res.on_goal_fraction, res.collisions, res.sum_of_costs,
                                sol.status if sol else "", int(sol.attrs.get("sum_of_costs", -1)) if sol else -1,
                                float(sol.attrs.get("wall_time", 0.0)) if sol else 0.0))
    return rows


def _shipped(summary: DemoSummary, cfg: DemoConfig, log: Callable[[str], None]) -> None:
    """The shipped model of each dimension, with eval's default inference, on every world; animates the first."""
    from primalctl.evaluation.animate import write_animation
    from primalctl.evaluation.inference import Inference
    from primalctl.evaluation.runner import run_episode

    for dim in sorted({r.dim for r in summary.rows}):
        policy = Inference(dim=dim).resolved()()  # eval's defaults, as `primalctl eval` takes them
        summary.shipped[dim] = policy.name
        for row in (r for r in summary.rows if r.dim == dim):
            with Dataset(summary.out_dir / row.dataset) as ds:
                rec = run_episode(policy, ds.world(row.index), cfg.max_steps, keep_paths=summary.animation is None)
            row.shipped_success, row.shipped_on_goal = rec.success, rec.on_goal_fraction
            row.shipped_cost = rec.sum_of_costs if rec.success else -1
            if summary.animation is None:
                summary.animation = write_animation([rec], summary.out_dir / "animation.gif")
        log(f"eval: shipped {policy.name} on every {dim}D world")


def write_details(summary: DemoSummary) -> Path:
    """Every world's row (expert, shipped model, short-trained network, baseline) as CSV."""
    import csv

    path = summary.out_dir / "demo-worlds.csv"
    with path.open("w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(["world", "agents", "expert", "expert_sum_of_costs", "expert_s", "shipped_success",
                      "shipped_sum_of_costs", "shipped_on_goal", "trained_success", "trained_on_goal",
                      "baseline_success", "baseline_on_goal"])
        for r in summary.rows:
            out.writerow([r.label, r.agents, r.expert_status, r.expert_cost, f"{r.expert_time:.3f}",
                          int(r.shipped_success), r.shipped_cost, f"{r.shipped_on_goal:.3f}",
                          "" if r.model_success is None else int(r.model_success),
                          "" if r.model_on_goal is None else f"{r.model_on_goal:.3f}", int(r.success),
                          f"{r.on_goal:.3f}"])
    return path


def _export_first_solved(path: Path, out: Path) -> Path | None:
    from primalctl.airsim.export import export_airsim

    with Dataset(path) as ds:
        for i in sorted(ds.solution_indices()):
            sol = ds.solution(i)
            if sol.paths is not None:
                export_airsim(ds.world(i), sol.paths, out, source=str(path), episode=i)
                return out
    return None


def _train_and_evaluate(out_dir: Path, cfg: DemoConfig, summary: DemoSummary, log: Callable[[str], None]) -> Path:
    import shutil

    from primalctl.config import load_config
    from primalctl.evaluation.runner import run_episode as eval_episode
    from primalctl.models.config import TrainConfig
    from primalctl.models.policy import ModelPolicy
    from primalctl.models.trainer import Budget, Trainer

    run_dir = out_dir / "train-2d"
    shutil.rmtree(run_dir, ignore_errors=True)
    train_cfg = load_config(TrainConfig, {"dim": 2, "workers": 4, "rollout": 32, "seed": cfg.seed,
                                          "data": str(out_dir / "worlds-2d.h5"), "world": {"max_steps": cfg.max_steps}})
    trainer = Trainer(train_cfg, run_dir, device="cpu")
    state = trainer.train(Budget(minutes=cfg.train_seconds / 60))
    log(f"train: {state.counters['episodes']} episodes, {state.counters['samples']} agent-steps in "
        f"{cfg.train_seconds:.0f} s -> {run_dir}/checkpoint.pt")
    policy = ModelPolicy(trainer.net, train_cfg, trainer.device, source=str(run_dir / "checkpoint.pt"))
    for row in summary.rows:
        if row.dataset != "worlds-2d.h5":
            continue
        with Dataset(out_dir / row.dataset) as ds:
            rec = eval_episode(policy, ds.world(row.index), cfg.max_steps)
        row.model_success, row.model_on_goal = rec.success, rec.on_goal_fraction
    log("eval: the demo-trained network on every 2D world (greedy)")
    return run_dir


def run_demo(out_dir: Path, cfg: DemoConfig = DemoConfig(), log: Callable[[str], None] = print) -> DemoSummary:
    from primalctl.expert.batch import SolveJob, solve_dataset

    out_dir.mkdir(parents=True, exist_ok=True)
    summary = DemoSummary(out_dir)
    plans = [("worlds-2d.h5", GenSpec(dim=2, size=cfg.size_2d, density=cfg.density_2d, agents=cfg.agents)),
             ("worlds-3d.h5", GenSpec(dim=3, size=cfg.size_3d, density=cfg.density_3d, agents=cfg.agents))]
    for name, spec in plans:
        path = out_dir / name
        path.unlink(missing_ok=True)  # the demo's own output: start afresh each run
        write_worlds(spec, cfg.worlds, cfg.seed, path)
        log(f"gen-maps: {cfg.worlds} {spec.dim}D worlds of side {spec.size} -> {path}")
        solved = solve_dataset(SolveJob(path, inflation=2.0, time_limit=cfg.expert_time_limit, workers=2))
        log(f"solve-expert: {solved.counts['solved']}/{solved.total} solved (inflation 2.0) -> {path}")
        summary.datasets.append(path)
        summary.rows.extend(_episodes(name, path, cfg))
    summary.run_dir = _train_and_evaluate(out_dir, cfg, summary, log)
    _shipped(summary, cfg, log)
    summary.details = write_details(summary)
    summary.airsim_dir = _export_first_solved(out_dir / "worlds-3d.h5", out_dir / "airsim-3d")
    if summary.airsim_dir:
        log(f"export-airsim: first solved 3D world -> {summary.airsim_dir}/ (settings.json, waypoints)")
    return summary
