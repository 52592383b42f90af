"""Where the shipped models live (``primalctl/models/shipped/primal-<dim>d-pred<N>.pt``, and
``primal-<dim>d-pred<N>-heuristic.pt`` for those trained with heuristic channels, ``...-intent.pt`` for those that
observe the neighbours' intentions, ``...-view<V>.pt`` for a view side other than the default one of their kind),
and the recipes that trained them
(``primalctl/models/recipes/``), without importing torch."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

SHIPPED_DIR = Path(__file__).resolve().parent / "models" / "shipped"


DEFAULT_VIEW = {2: 11, 3: 7}  # the view side of the shipped models whose names carry none


def shipped_model_path(dim: int, pred_step: int, heuristic: bool = False, view: int | None = None,
                       intent: bool = False) -> Path:
    view_part = f"-view{view}" if view is not None and view != DEFAULT_VIEW.get(dim) else ""
    suffix = ("-intent" if intent else "") + view_part
    return SHIPPED_DIR / f"primal-{dim}d-pred{pred_step}{'-heuristic' if heuristic else ''}{suffix}.pt"


# the shipped model eval runs under PRIMAL's own test (--shield none) when no model option is given, per
# dimension: the file of the best decentralised model on validation worlds (docs/results.md, "PRIMAL's own test"),
# run as a --checkpoint would be; a dimension not listed uses the shielded default's model
UNSHIELDED_DEFAULTS: dict[int, str] = {2: "primal-2d-pred2-heuristic.pt", 3: "primal-3d-pred2-heuristic-view11.pt"}


RECIPES_DIR = Path(__file__).resolve().parent / "models" / "recipes"


@dataclass(frozen=True)
class Recipe:
    """A shipped model's training recipe (``primalctl/models/recipes/<name>.yaml``): what `train` runs with no
    --config, so that the first command a user types learns what the shipped model learned."""

    name: str
    model: str  # the shipped model it made
    full: str  # how far the whole recipe goes

    @property
    def path(self) -> Path:
        return RECIPES_DIR / f"{self.name}.yaml"


# per dimension, for PRIMAL (pred_step 0) and PRIMALc (any other pred_step: the pred_step 2 model's recipe with
# the pred_step asked for): the recipes of the models eval uses by default
DEFAULT_RECIPES = {
    (2, False): Recipe("learn-2d-pred0-heuristic", "primal-2d-pred0-heuristic.pt", "30 CPU minutes"),
    (2, True): Recipe("learn-2d-pred2-heuristic-neighbours", "primal-2d-pred2-heuristic.pt",
                      "60 CPU minutes, then 180 of continue-2d-pred2-heuristic-neighbours"),
    (3, False): Recipe("learn-3d-pred0", "primal-3d-pred0.pt", "30 CPU minutes"),
    (3, True): Recipe("learn-3d-pred2", "primal-3d-pred2.pt", "30 CPU minutes"),
}


def default_recipe(dim: int, pred_step: int) -> Recipe | None:
    return DEFAULT_RECIPES.get((dim, pred_step > 0))


def recipe_names() -> list[str]:
    return sorted(p.stem for p in RECIPES_DIR.glob("*.yaml"))
