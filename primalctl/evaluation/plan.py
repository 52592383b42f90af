"""Checks ``primalctl eval`` makes before any episode runs: outputs can be written, the model's options agree with
its checkpoint and its worlds, the policy loads."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from primalctl.evaluation.cells import CellWorlds
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.inference import Inference
from primalctl.evaluation.policy import BatchPolicy, checkpoint_observation


def plan_outputs(out: Path, save_paths: Path | None, animate: int, workers: int) -> None:
    """Refuse an output folder that is a file, a paths file in a missing folder (other than the output folder,
    which the run makes once every check has passed: a refused command leaves nothing behind) and negative
    counts."""
    if animate < 0:
        raise EvaluationError(f"--animate {animate} must be 0 (none) or a number of episodes")
    if workers < 1:
        raise EvaluationError(f"--workers {workers} must be at least 1")
    if out.exists() and not out.is_dir():
        raise EvaluationError(f"--out {out} is a file; give a folder for the results")
    if save_paths is not None and not save_paths.parent.is_dir() and save_paths.parent.resolve() != out.resolve():
        raise EvaluationError(f"cannot write {save_paths}: folder {save_paths.parent} does not exist")


@dataclass(frozen=True)
class ModelChoice:
    """eval's --dim, --pred-step, --heuristic and --view once a --checkpoint has filled in those left out (None:
    the option's own default). ``dim_from`` names what set ``dim``: the checkpoint, '--dim', or None.
    ``shipped_default``: the model is the shipped one and no option chose which (``for_protocol`` may pick it).
    ``checkpoint``: the model's file where one was given or chosen (None: the shipped model the options name)."""

    dim: int | None
    pred_step: int
    heuristic: bool | None
    view: int | None
    dim_from: str | None
    shipped_default: bool = False
    checkpoint: str | None = None

    def for_protocol(self, cells: list[CellWorlds], unshielded: bool) -> ModelChoice:
        """Under PRIMAL's own test (``unshielded``), the shipped model chosen for it in the worlds' dimension
        (``shipped.UNSHIELDED_DEFAULTS``) in place of the shielded default's, where no option chose one."""
        from primalctl.shipped import SHIPPED_DIR, UNSHIELDED_DEFAULTS

        dims = {cw.cell.dim for cw in cells}
        dim = self.dim if self.dim is not None else (next(iter(dims)) if len(dims) == 1 else None)
        if not (self.shipped_default and unshielded and dim in UNSHIELDED_DEFAULTS):
            return self
        return model_choice("model", SHIPPED_DIR / UNSHIELDED_DEFAULTS[dim], dim, None, None, None)


def model_choice(kind: str, checkpoint: Path | None, dim: int | None, pred_step: int | None,
                 heuristic: bool | None, view: int | None) -> ModelChoice:
    """The options with a --checkpoint's observation spec in place of those left out; one given that contradicts
    it is a one-line error. Without a checkpoint (or for another policy, which refuses one), the options as
    given. ``view`` only picks a shipped model, so with a checkpoint it is checked and dropped."""
    if kind != "model" or checkpoint is None:
        chosen = pred_step is not None or heuristic is not None or view is not None
        return ModelChoice(dim, 0 if pred_step is None else pred_step, heuristic, view,
                           None if dim is None else "--dim", kind == "model" and not chosen,
                           None if checkpoint is None else str(checkpoint))  # another policy refuses it
    spec = checkpoint_observation(checkpoint)
    given = {"--dim": (dim, spec.dim, f"for {spec.dim}D"),
             "--pred-step": (pred_step, spec.pred_steps, f"with pred_step {spec.pred_steps}"),
             "--view": (view, spec.view_size, f"with view side {spec.view_size}"),
             "--heuristic" if heuristic else "--no-heuristic":
                 (heuristic, spec.heuristic, f"with{'' if spec.heuristic else 'out'} heuristic channels")}
    clash = {flag: (value, trained) for flag, (value, saved, trained) in given.items()
             if value is not None and value != saved}
    if clash:
        asked = " ".join(flag if isinstance(v, bool) else f"{flag} {v}" for flag, (v, _) in clash.items())
        raise EvaluationError(f"{checkpoint} was trained {' '.join(t for _, t in clash.values())}, not {asked}; "
                              f"leave out {' and '.join(clash)} (eval reads {'them' if len(clash) > 1 else 'it'} "
                              "from the checkpoint) or give another checkpoint")
    return ModelChoice(spec.dim, spec.pred_steps, heuristic, None, str(checkpoint), checkpoint=str(checkpoint))


def check_dimension(cells: list[CellWorlds], choice: ModelChoice) -> None:
    """Refuse --data or --map worlds of another dimension than --dim or the checkpoint's (generated worlds and
    the suite are drawn in that dimension)."""
    dims = {cw.cell.dim for cw in cells}
    if choice.dim is None or len(dims) != 1 or dims == {choice.dim}:
        return  # worlds mixing 2D and 3D: policy_for refuses them
    cell = cells[0].cell
    where, (theirs,) = f"--{'data' if cell.source == 'dataset' else 'map'} {cell.map}", dims
    if choice.dim_from == "--dim":
        raise EvaluationError(f"--dim {choice.dim} contradicts the {theirs}D worlds of {where}; leave out --dim "
                              "(the worlds set it)")
    raise EvaluationError(f"{choice.dim_from} was trained for {choice.dim}D, not the {theirs}D worlds of {where}; "
                          f"give {choice.dim}D worlds or another checkpoint")


def policy_for(inference: Inference, cells: list[CellWorlds]) -> tuple[Inference, BatchPolicy]:
    """``inference`` for the dimension of ``cells``, resolved (every option checked, defaults filled in), and the
    policy built from it here (fails fast); the resolved Inference is the factory worker processes build theirs
    from."""
    dims = sorted({cw.cell.dim for cw in cells})
    if len(dims) > 1:
        raise EvaluationError("the worlds mix 2D and 3D; evaluate one dimension at a time")
    resolved = replace(inference, dim=dims[0]).resolved()
    return resolved, resolved()
