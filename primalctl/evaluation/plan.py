"""Checks ``primalctl eval`` makes before any episode runs: outputs can be written, the policy loads."""

from __future__ import annotations

from pathlib import Path

from primalctl.evaluation.cells import CellWorlds
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.policy import BatchPolicy, PolicyFactory, policy_factory


def plan_outputs(out: Path, save_paths: Path | None, animate: int, workers: int) -> None:
    """Create the output folder; refuse a paths file in a missing folder and negative counts."""
    if animate < 0:
        raise EvaluationError(f"--animate {animate} must be 0 (none) or a number of episodes")
    if workers < 1:
        raise EvaluationError(f"--workers {workers} must be at least 1")
    if out.exists() and not out.is_dir():
        raise EvaluationError(f"--out {out} is a file; give a folder for the results")
    if save_paths is not None and not save_paths.parent.is_dir():
        raise EvaluationError(f"cannot write {save_paths}: folder {save_paths.parent} does not exist")
    out.mkdir(parents=True, exist_ok=True)


def _check_rules(kind: str, hold_goal: int, give_way: int, give_way_reach: int, give_way_stay_off: int,
                 detour: int) -> None:
    """One-line errors for the inference rules' options (docs/evaluation.md)."""
    if hold_goal < 0:
        raise EvaluationError(f"--hold-goal {hold_goal} must be 0 (off) or a radius in cells, e.g. 3")
    if give_way < 0:
        raise EvaluationError(f"--give-way {give_way} must be 0 (off) or a number of steps, e.g. 5")
    if give_way_reach < 1:
        raise EvaluationError(f"--give-way-reach {give_way_reach} must be 1 (neighbours only) or more moves, e.g. 2")
    if give_way_stay_off < 0:
        raise EvaluationError(f"--give-way-stay-off {give_way_stay_off} must be 0 (off) or a number of steps, e.g. 3")
    if detour < 0:
        raise EvaluationError(f"--detour {detour} must be 0 (off) or a number of steps, e.g. 5")
    for flag, value in (("--give-way-reach", give_way_reach != 1), ("--give-way-stay-off", give_way_stay_off)):
        if value and not give_way:
            raise EvaluationError(f"{flag} tunes --give-way; add --give-way K (e.g. 5)")
    for flag, value in (("--hold-goal", hold_goal), ("--give-way", give_way), ("--detour", detour)):
        if kind != "model" and value:
            raise EvaluationError(f"{flag} is for --policy model, not {kind}")


def policy_for(kind: str, cells: list[CellWorlds], checkpoint: Path | None, pred_step: int, device: str,
               sample: bool, bf16: bool = False, heuristic: bool = False,
               temperature: float = 1.0, hold_goal: int = 0,
               give_way: int = 0, give_way_reach: int = 1,
               give_way_stay_off: int = 0, detour: int = 0) -> tuple[PolicyFactory, BatchPolicy]:
    """The policy's factory (for worker processes) and the policy built once here (fails fast)."""
    dims = sorted({cw.cell.dim for cw in cells})
    if len(dims) > 1:
        raise EvaluationError("the worlds mix 2D and 3D; evaluate one dimension at a time")
    if pred_step < 0:
        raise EvaluationError(f"--pred-step {pred_step} must be 0 (PRIMAL) or more (PRIMALc)")
    if kind != "model" and checkpoint is not None:
        raise EvaluationError(f"--checkpoint is for --policy model, not {kind}")
    if kind != "model" and heuristic:
        raise EvaluationError(f"--heuristic is for --policy model, not {kind}")
    if not temperature > 0:
        raise EvaluationError(f"--temperature {temperature} must be above 0 (1: the policy's own probabilities)")
    if temperature != 1.0 and not sample:
        raise EvaluationError(f"--temperature {temperature:g} scales sampled actions; add --sample "
                              "(greedy actions have no temperature)")
    _check_rules(kind, hold_goal, give_way, give_way_reach, give_way_stay_off, detour)
    factory = policy_factory(kind, checkpoint=str(checkpoint) if checkpoint else None, dim=dims[0],
                             pred_step=pred_step, device=device, sample=sample, bf16=bf16, heuristic=heuristic,
                             temperature=temperature, hold_goal=hold_goal, give_way=give_way,
                             give_way_reach=give_way_reach, give_way_stay_off=give_way_stay_off, detour=detour)
    return factory, factory()
