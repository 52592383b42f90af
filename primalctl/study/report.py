"""The communication study's answers: per arm its training curve and evaluation (study.csv), the paper's Fig. 7
(imitation loss and episode length against episodes, mean and spread over seeds), and each claim of the paper
stated with its numbers (claims.md). A difference is called one only where it exceeds two standard errors."""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from primalctl.study.config import Arm, StudyConfig, arms, base_config, view_radius
from primalctl.study.runner import TIMES_FILE, eval_dir


def job_hours(out: Path) -> float:
    path = out / "logs" / TIMES_FILE
    if not path.exists():
        return 0.0
    return sum(float(line.split(",")[-2]) for line in path.read_text().splitlines() if line) / 3600

CONVERGED_WITHIN = 0.10  # converged: the smoothed imitation loss first within 10% of its final level
FINAL_SHARE = 0.10  # the final level: the mean over the last 10% of updates


def read_curve(run: Path) -> dict[str, np.ndarray]:
    with open(run / "metrics.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r.get("loss_imitation") not in (None, "")]
    cols = ("episodes", "samples", "elapsed_s", "loss_imitation", "episode_length")
    return {c: np.array([float(r[c]) if r.get(c) not in (None, "") else np.nan for r in rows]) for c in cols}


def converged_at(curve: dict[str, np.ndarray]) -> tuple[float, float]:
    """The final imitation loss and the episodes after which the smoothed loss first came within
    ``CONVERGED_WITHIN`` of it."""
    loss = curve["loss_imitation"]
    final = float(np.mean(loss[-max(1, int(len(loss) * FINAL_SHARE)):]))
    hit = np.nonzero(smooth_full(loss) <= final * (1 + CONVERGED_WITHIN))[0]
    k = int(hit[0]) if len(hit) else len(loss) - 1
    return final, float(curve["episodes"][k])


@dataclass
class ArmResult:
    arm: Arm
    final_loss: float
    converge_episodes: float
    episodes: float
    samples: float
    hours: float
    success: dict[str, float]  # per shield: mean success over the cells


def arm_result(out: Path, study: StudyConfig, arm: Arm) -> ArmResult:
    curve = read_curve(out / "runs" / arm.name)
    final, conv = converged_at(curve)
    part = next(p for p in study.dims if p.dim == arm.dim)
    success = {}
    for shield in study.shields:
        rates = []
        for cell in part.cells:
            path = eval_dir(out, arm, shield, cell) / "results.json"
            rates += [json.loads(path.read_text())[0]["success_rate"]] if path.exists() else []
        success[shield] = float(np.mean(rates)) if len(rates) == len(part.cells) else math.nan
    return ArmResult(arm, final, conv, float(curve["episodes"][-1]), float(curve["samples"][-1]),
                     float(curve["elapsed_s"][-1]) / 3600, success)


def mean_se(values: list[float]) -> tuple[float, float]:
    v = np.array([x for x in values if x == x], float)
    if len(v) == 0:
        return math.nan, math.nan
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v))) if len(v) > 1 else math.nan


def verdict(a: tuple[float, float], b: tuple[float, float], higher: str, lower: str) -> str:
    """``higher`` when a exceeds b by more than two standard errors of the difference, ``lower`` the other way,
    else no difference."""
    se = math.hypot(a[1], b[1])
    if not se == se:
        return "no spread to judge by (one seed)"
    if se == 0:
        return "no difference (every seed alike)" if a[0] == b[0] else "a difference with no spread between seeds"
    d = a[0] - b[0]
    return higher if d > 2 * se else lower if d < -2 * se else "no difference beyond two standard errors"


def write_csv(results: list[ArmResult], path: Path, shields: tuple[str, ...]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["dim", "pred_step", "prediction", "lr", "seed", "episodes", "agent_steps", "cpu_hours",
                    "final_imitation_loss", "episodes_to_converge", *(f"success_{s}" for s in shields)])
        for r in results:
            a = r.arm
            w.writerow([a.dim, a.pred_step, a.prediction, a.lr, a.seed, int(r.episodes), int(r.samples),
                        round(r.hours, 3), round(r.final_loss, 4), int(r.converge_episodes),
                        *(round(r.success[s], 4) for s in shields)])


def plot_fig7(out: Path, study: StudyConfig, dim: int) -> Path:
    """Imitation loss and episode length against episodes, per pred_step (Boltzmann, the recipe's learning
    rate): the mean over seeds and a band of one standard deviation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    part = next(p for p in study.dims if p.dim == dim)
    groups = _main_groups(study, dim)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for p in part.pred_steps:
        curves = [read_curve(out / "runs" / a.name) for a in groups[p]]
        top = min(c["episodes"][-1] for c in curves)
        grid = np.linspace(0, top, 100)
        for ax, key in zip(axes, ("loss_imitation", "episode_length"), strict=True):
            ys = np.array([np.interp(grid, c["episodes"], smooth_full(c[key])) for c in curves])
            m, s = ys.mean(0), ys.std(0)
            label = "PRIMAL" if p == 0 else f"PRIMALc, pred_step {p}"
            ax.plot(grid, m, label=label)
            ax.fill_between(grid, m - s, m + s, alpha=0.2)
    for ax, title in zip(axes, ("imitation loss", "episode length"), strict=True):
        ax.set_xlabel("episodes")
        ax.set_title(f"{dim}D: {title} (mean and sd over {len(study.seeds)} seeds)")
    axes[0].legend()
    fig.tight_layout()
    path = out / f"fig7-{dim}d.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def smooth_full(values: np.ndarray) -> np.ndarray:
    """A running mean of the same length (a window of a twentieth of the run), NaNs carried over."""
    v = np.where(np.isnan(values), np.nanmean(values) if np.isfinite(values).any() else 0.0, values)
    w = max(1, len(v) // 20)
    c = np.cumsum(np.insert(v, 0, 0.0))
    idx = np.arange(1, len(v) + 1)
    lo = np.maximum(0, idx - w)
    return (c[idx] - c[lo]) / (idx - lo)


def _main_groups(study: StudyConfig, dim: int) -> dict[int, list[Arm]]:
    part = next(p for p in study.dims if p.dim == dim)
    lr0 = base_config(part).lr
    return {p: [a for a in arms(study) if a.dim == dim and a.pred_step == p and a.prediction == "boltzmann"
                and a.lr == lr0 and a.seed in study.seeds] for p in part.pred_steps}


def _fmt(x: tuple[float, float], scale: float = 1.0, digits: int = 3) -> str:
    m, s = x
    if m != m:
        return "-"
    return f"{m * scale:.{digits}f}" + (f" ± {s * scale:.{digits}f}" if s == s else "")


def claims(out: Path, study: StudyConfig, results: dict[str, ArmResult],
           preface: tuple[str, ...] = ()) -> list[str]:
    """The paper's claims, one section per dimension, with the numbers behind each verdict; ``preface``: lines put
    under the title."""
    lines = ["# Does communication help? The study's answers", "", *preface,
             f"Means ± one standard error over seeds {list(study.seeds)}; a difference is called one only beyond "
             "two standard errors. Converged: the smoothed imitation loss first within "
             f"{CONVERGED_WITHIN:.0%} of its final level (the mean of the last {FINAL_SHARE:.0%} of updates). "
             f"Success: the mean over the evaluation cells, {study.episodes} episodes each, seed {study.eval_seed}.",
             ""]
    for part in study.dims:
        groups = _main_groups(study, part.dim)
        get = {p: [results[a.name] for a in arms_] for p, arms_ in groups.items()}
        loss = {p: mean_se([r.final_loss for r in rs]) for p, rs in get.items()}
        conv = {p: mean_se([r.converge_episodes for r in rs]) for p, rs in get.items()}
        hours = {p: mean_se([r.hours for r in rs]) for p, rs in get.items()}
        succ = {s: {p: mean_se([r.success[s] for r in rs]) for p, rs in get.items()} for s in study.shields}
        lines += [f"## {part.dim}D ({part.recipe}, {part.steps:,} agent-steps per run, view radius "
                  f"{view_radius(part)}; cells {', '.join(part.cells)})", "",
                  "| pred_step | final imitation loss | episodes to converge | CPU hours | "
                  + " | ".join(f"success, shield {s}" for s in study.shields) + " |",
                  "|---|---|---|---|" + "---|" * len(study.shields)]
        for p in part.pred_steps:
            lines.append(f"| {p} | {_fmt(loss[p])} | {_fmt(conv[p], digits=0)} | {_fmt(hours[p], digits=2)} | "
                         + " | ".join(_fmt(succ[s][p], 100, 0) for s in study.shields) + " |")
        lines.append("")
        for p in part.pred_steps[1:]:
            said = verdict(loss[0], loss[p], "lower with prediction maps (holds)",
                           "higher with prediction maps (does not hold)")
            lines.append(f"- Claim 1, pred_step {p}: final imitation loss {said}.")
            ratio = conv[p][0] / conv[0][0] if conv[0][0] else math.nan
            lines.append(f"- Claim 2, pred_step {p}: {ratio:.2f} times PRIMAL's episodes to converge; "
                         f"{verdict(conv[p], conv[0], 'PRIMALc needs more', 'PRIMALc needs fewer')}.")
        lines += _sensitivity(study, part, results, base_config(part).lr)
        beyond = [p for p in part.pred_steps if p > view_radius(part)]
        inside = [p for p in part.pred_steps if 0 < p <= view_radius(part)]
        for s in study.shields:
            if beyond and inside:
                b, i = beyond[0], max(inside)
                lines.append(f"- Claim 4a (shield {s}): pred_step {b}, beyond the view's radius, against {i}: "
                             f"{verdict(succ[s][b], succ[s][i], 'beyond solves more', 'beyond solves less')}.")
        lines += _greedy(study, part, results, base_config(part).lr)
        lines.append("")
    return lines


def _sensitivity(study: StudyConfig, part, results: dict[str, ArmResult], lr0: float) -> list[str]:
    if not study.lrs:
        return ["- Claim 3: no learning-rate sweep in this study (lrs)."]
    out = []
    for p in part.pred_steps:
        by_lr = {}
        for lr in sorted(set(study.lrs) | {lr0}):
            rs = [results[Arm(part.dim, p, "boltzmann", lr, s).name] for s in study.sweep_seeds]
            by_lr[lr] = float(np.mean([r.final_loss for r in rs]))
        spread = max(by_lr.values()) - min(by_lr.values())
        out.append(f"- Claim 3, pred_step {p}: final imitation loss by learning rate "
                   + ", ".join(f"{lr:g}: {v:.3f}" for lr, v in by_lr.items())
                   + f" (range {spread:.3f}; seeds {list(study.sweep_seeds)})")
    return out


def _greedy(study: StudyConfig, part, results: dict[str, ArmResult], lr0: float) -> list[str]:
    out = []
    for p in study.greedy:
        g = [results[Arm(part.dim, p, "greedy", lr0, s).name] for s in study.seeds]
        b = [results[Arm(part.dim, p, "boltzmann", lr0, s).name] for s in study.seeds]
        for s in study.shields:
            gs, bs = mean_se([r.success[s] for r in g]), mean_se([r.success[s] for r in b])
            out.append(f"- Claim 4b (pred_step {p}, shield {s}): greedy prediction {_fmt(gs, 100, 0)}% against "
                       f"Boltzmann {_fmt(bs, 100, 0)}%: "
                       f"{verdict(gs, bs, 'greedy solves more', 'greedy solves less')}.")
    return out


def write_report(out: Path, study: StudyConfig, partial_of: StudyConfig | None = None) -> list[Path]:
    """study.csv, claims.md and the Fig. 7 plots of ``study``'s arms; ``partial_of``: the whole study, of which
    ``study`` is the finished part (``runner.finished_part``), which claims.md then says first."""
    results = {a.name: arm_result(out, study, a) for a in arms(study)}
    write_csv(list(results.values()), out / "study.csv", study.shields)
    total = sum(r.hours for r in results.values())
    head: tuple[str, ...] = ()
    if partial_of is not None:
        left = len(arms(partial_of)) - len(results)
        head = (f"**Partial**: the {len(results)} finished training runs of {len(arms(partial_of))} (dimensions "
                f"{', '.join(f'{p.dim}D' for p in study.dims)}, seeds {list(study.seeds)}"
                + ("" if study.lrs else ", no learning-rate sweep yet") + f"); {left} runs still to train.", "")
    lines = [*claims(out, study, results, head), f"Training: {len(results)} runs, {total:.2f} CPU hours in all "
             f"(one thread each); every job's wall time: {out / 'logs' / TIMES_FILE}, "
             f"{job_hours(out):.2f} hours in all, evaluation included."]
    (out / "claims.md").write_text("\n".join(lines) + "\n")
    return [out / "study.csv", out / "claims.md", *(plot_fig7(out, study, p.dim) for p in study.dims)]
