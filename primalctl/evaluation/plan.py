"""Checks ``primalctl eval`` makes before any episode runs: outputs can be written, the model's options agree with
its checkpoint and its worlds, the policy loads."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from primalctl.core.lacam import LACAM_NODES, SearchBudget
from primalctl.evaluation.cells import CellWorlds
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.policy import BatchPolicy, PolicyFactory, checkpoint_observation, policy_factory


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
    ``shipped_default``: the model is the shipped one and no option chose which (``for_protocol`` may pick it)."""

    dim: int | None
    pred_step: int
    heuristic: bool | None
    view: int | None
    dim_from: str | None
    shipped_default: bool = False

    def for_protocol(self, cells: list[CellWorlds], unshielded: bool) -> ModelChoice:
        """Under PRIMAL's own test (``unshielded``), the shipped model chosen for it in the worlds' dimension
        (``shipped.UNSHIELDED_DEFAULTS``) in place of the shielded default's, where no option chose one."""
        from primalctl.shipped import UNSHIELDED_DEFAULTS

        dims = {cw.cell.dim for cw in cells}
        dim = self.dim if self.dim is not None else (next(iter(dims)) if len(dims) == 1 else None)
        if not (self.shipped_default and unshielded and dim in UNSHIELDED_DEFAULTS):
            return self
        pred_step, heuristic = UNSHIELDED_DEFAULTS[dim]
        return replace(self, pred_step=pred_step, heuristic=heuristic, shipped_default=False)


def model_choice(kind: str, checkpoint: Path | None, dim: int | None, pred_step: int | None,
                 heuristic: bool | None, view: int | None) -> ModelChoice:
    """The options with a --checkpoint's observation spec in place of those left out; one given that contradicts
    it is a one-line error. Without a checkpoint (or for another policy, which refuses one), the options as
    given. ``view`` only picks a shipped model, so with a checkpoint it is checked and dropped."""
    if kind != "model" or checkpoint is None:
        chosen = pred_step is not None or heuristic is not None or view is not None
        return ModelChoice(dim, 0 if pred_step is None else pred_step, heuristic, view,
                           None if dim is None else "--dim", kind == "model" and not chosen)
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
    return ModelChoice(spec.dim, spec.pred_steps, heuristic, None, str(checkpoint))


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


LACAM_REFINE = 1000  # rounds of large neighbourhood search on a plan LaCAM found (docs/results.md: why)
MAX_REFINE = 1_000_000
DEFAULT_SHIELD = "lacam"  # for the model and PIBT (docs/results.md: why)


def _check_budget(shield: str, lacam_nodes: int | None, time_limit: float | None) -> SearchBudget:
    """The LaCAM search's budget (--lacam-nodes, --time-limit; the default node budget where neither is given, none
    where only --time-limit is), or a one-line error."""
    for flag, value in (("--lacam-nodes", lacam_nodes), ("--time-limit", time_limit)):
        if value is not None and shield != "lacam":
            raise EvaluationError(f"{flag} sets the budget of --shield lacam; add --shield lacam")
    if lacam_nodes is not None and lacam_nodes < 1:
        raise EvaluationError(f"--lacam-nodes {lacam_nodes} must be at least 1 (default {LACAM_NODES})")
    if time_limit is None:
        return SearchBudget() if lacam_nodes is None else SearchBudget(lacam_nodes)
    if not 0 < time_limit < math.inf:
        raise EvaluationError(f"--time-limit {time_limit:g} must be a number of seconds above 0 (leave it out: "
                              "--lacam-nodes alone bounds the search)")
    return SearchBudget(lacam_nodes, time_limit)


def _check_shield(kind: str, shield: str | None, lacam_nodes: int | None, lacam_refine: int | None = None,
                  time_limit: float | None = None) -> tuple[str, SearchBudget, int]:
    """The shield, LaCAM's search budget and its refinement rounds to use (defaults filled in), or a one-line
    error."""
    from primalctl.core.shield import SHIELDS

    if shield is not None and shield not in SHIELDS:
        raise EvaluationError(f"--shield {shield!r} is not one of {', '.join(SHIELDS)}")
    if kind == "shortest-path" and shield is not None:
        raise EvaluationError("--policy shortest-path acts without a shield; --policy pibt is the same preferences "
                              "under the shield")
    if kind == "pibt" and shield == "none":
        raise EvaluationError("--policy pibt is shortest-path preferences under the shield; without one it is "
                              "--policy shortest-path")
    shield = shield or ("none" if kind == "shortest-path" else DEFAULT_SHIELD)
    budget = _check_budget(shield, lacam_nodes, time_limit)
    if lacam_refine is not None and shield != "lacam":
        raise EvaluationError("--lacam-refine refines the plans of --shield lacam; add --shield lacam")
    if lacam_refine is not None and not 0 <= lacam_refine <= MAX_REFINE:
        raise EvaluationError(f"--lacam-refine {lacam_refine} must be between 0 (off) and {MAX_REFINE:,} rounds "
                              f"(default {LACAM_REFINE})")
    refine = (LACAM_REFINE if lacam_refine is None else lacam_refine) if shield == "lacam" else 0
    return shield, budget, refine


def policy_for(kind: str, cells: list[CellWorlds], checkpoint: Path | None, pred_step: int, device: str,
               sample: bool | None = None, bf16: bool = False, heuristic: bool | None = None,
               temperature: float = 1.0, shield: str | None = None, lacam_nodes: int | None = None,
               lacam_refine: int | None = None, view: int | None = None,
               time_limit: float | None = None) -> tuple[PolicyFactory, BatchPolicy]:
    """The policy's factory (for worker processes) and the policy built once here (fails fast). None takes the
    default: ``shield`` LaCAM for the model and PIBT, none for the shortest-path baseline; ``heuristic`` the shipped
    2D model with heuristic channels (there is none in 3D; with ``checkpoint``: whatever it observes); ``sample``
    on under a shield (the network's draws break PIBT's ties at random, as PIBT's own order does), off without;
    ``time_limit`` no clock (given: LaCAM's search also stops after that many seconds; its refinement does not)."""
    dims = sorted({cw.cell.dim for cw in cells})
    if len(dims) > 1:
        raise EvaluationError("the worlds mix 2D and 3D; evaluate one dimension at a time")
    return policy_for_dim(kind, dims[0], checkpoint, pred_step, device, sample, bf16, heuristic, temperature, shield,
                          lacam_nodes, lacam_refine, view, time_limit)


def policy_for_dim(kind: str, dim: int, checkpoint: Path | None, pred_step: int, device: str,
                   sample: bool | None = None, bf16: bool = False, heuristic: bool | None = None,
                   temperature: float = 1.0, shield: str | None = None, lacam_nodes: int | None = None,
                   lacam_refine: int | None = None, view: int | None = None,
                   time_limit: float | None = None) -> tuple[PolicyFactory, BatchPolicy]:
    """``policy_for`` for worlds of dimension ``dim`` (the demo's way to eval's default inference)."""
    if pred_step < 0:
        raise EvaluationError(f"--pred-step {pred_step} must be 0 (PRIMAL) or more (PRIMALc)")
    for flag, value in (("--checkpoint", checkpoint is not None), ("--heuristic", heuristic),
                        ("--sample", sample), ("--temperature", temperature != 1.0), ("--view", view is not None)):
        if kind != "model" and value:
            raise EvaluationError(f"{flag} is for --policy model, not {kind}")
    if view is not None and checkpoint is not None:
        raise EvaluationError("--view picks a shipped model; a --checkpoint observes the view it was trained with: "
                              "drop one of them")
    if view is not None and not (view >= 3 and view % 2 == 1):
        raise EvaluationError(f"--view {view} must be an odd side of at least 3 (the agent at its centre)")
    if not temperature > 0:
        raise EvaluationError(f"--temperature {temperature} must be above 0 (1: the policy's own probabilities)")
    shield, budget, lacam_refine = _check_shield(kind, shield, lacam_nodes, lacam_refine, time_limit)
    model = kind == "model"
    sample = model and (shield != "none" if sample is None else sample)
    heuristic = model and (dim == 2 and checkpoint is None if heuristic is None else heuristic)
    if temperature != 1.0 and not sample:
        raise EvaluationError(f"--temperature {temperature:g} scales sampled preferences; drop --greedy "
                              "(greedy ranks have no temperature)")
    factory = policy_factory(kind, checkpoint=str(checkpoint) if checkpoint else None, dim=dim,
                             pred_step=pred_step, device=device, sample=sample, bf16=bf16, heuristic=heuristic,
                             temperature=temperature, shield=shield, budget=budget,
                             lacam_refine=lacam_refine,  # view only when given: journals keep their fingerprint
                             **({"view": view} if view is not None else {}))
    return factory, factory()
