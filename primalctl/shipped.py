"""Where the shipped models live (``primalctl/models/shipped/primal-<dim>d-pred<N>.pt``, and
``primal-<dim>d-pred<N>-heuristic.pt`` for those trained with heuristic channels, ``...-view<V>.pt`` for a view
side other than the default one of their kind), without importing torch."""

from __future__ import annotations

from pathlib import Path

SHIPPED_DIR = Path(__file__).resolve().parent / "models" / "shipped"


DEFAULT_VIEW = {2: 11, 3: 7}  # the view side of the shipped models whose names carry none


def shipped_model_path(dim: int, pred_step: int, heuristic: bool = False, view: int | None = None) -> Path:
    suffix = f"-view{view}" if view is not None and view != DEFAULT_VIEW.get(dim) else ""
    return SHIPPED_DIR / f"primal-{dim}d-pred{pred_step}{'-heuristic' if heuristic else ''}{suffix}.pt"
