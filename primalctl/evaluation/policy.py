"""Team policies for evaluation: two scripted ``BatchPolicy``s and the factories that build policies in workers.

A ``BatchPolicy`` (``planning.base``) acts for the whole team at once: ``reset(env)`` starts an episode on a
``MAPFEnv`` and ``act(env, obs, info)`` returns an (N,) int array of actions. Greedy or sampled actions are the
policy's business. The runner replaces actions that ``info["valid_actions"]`` forbids by stay and counts them
(paper 5.2), unless the policy sets ``replace_invalid = False``: a scripted policy that plans under the
collision model itself (``ExpertReplay``), whose "follow the agent ahead" moves the stricter mask forbids.

Worker processes cannot share a policy object, so evaluation passes a picklable ``Factory`` (eval's
``Inference``, or a ``PolicyFactory``: a module-level function and its keyword arguments) and each worker builds
its own policy.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from primalctl.core.baselines import ShortestPathPolicy
from primalctl.core.env import MAPFEnv
from primalctl.core.grid import action_deltas
from primalctl.core.observation import ObservationSpec
from primalctl.core.world import World, world_hash
from primalctl.errors import PrimalError
from primalctl.evaluation.errors import EvaluationError
from primalctl.planning.base import BatchPolicy
from primalctl.planning.shield import DistanceRanker
from primalctl.planning.shielded import DistanceGuided, shielded

if TYPE_CHECKING:
    from primalctl.evaluation.inference import Inference


class ShortestPathBaseline(BatchPolicy):
    """Every agent steps greedily along its own shortest path (``core.baselines.ShortestPathPolicy``)."""

    name = "shortest-path"

    def __init__(self) -> None:
        self._greedy: ShortestPathPolicy | None = None

    def reset(self, env: MAPFEnv) -> None:
        self._greedy = ShortestPathPolicy(env.world)

    def act(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        assert self._greedy is not None, "call reset(env) first"
        return self._greedy(env.positions, info["valid_actions"])


def world_key(world: World) -> str:
    """A fingerprint of a world's obstacles, starts and goals (to look up its expert paths): ``world_hash``."""
    return world_hash(world).hexdigest()


def moves_to_actions(here: np.ndarray, there: np.ndarray) -> np.ndarray:
    """(N,) actions taking every agent from ``here`` to ``there`` (unit moves or stays)."""
    deltas = action_deltas(here.shape[1])
    match = ((there - here)[:, None, :] == deltas[None]).all(axis=2)
    if not match.any(axis=1).all():
        agent = int(np.flatnonzero(~match.any(axis=1))[0])
        raise EvaluationError(f"agent {agent} moves from {here[agent].tolist()} to {there[agent].tolist()}, "
                              "not a unit move")
    return np.argmax(match, axis=1)


@dataclass
class ExpertReplay(BatchPolicy):
    """Follows given joint paths (T+1, N, D) step by step, then stays: the expert as a policy.

    ``paths`` maps ``world_key(world)`` to that world's paths, so one replay serves many worlds.
    """

    paths: dict[str, np.ndarray]
    name: str = "expert-replay"
    replace_invalid: bool = False
    _current: np.ndarray | None = field(default=None, init=False, repr=False)

    def reset(self, env: MAPFEnv) -> None:
        key = world_key(env.world)
        if key not in self.paths:
            raise EvaluationError(f"no expert paths for world {env.world.name or key[:10]}; solve it first")
        self._current = np.asarray(self.paths[key], dtype=np.int64)

    def act(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        assert self._current is not None, "call reset(env) first"
        t = env.steps
        if t + 1 >= len(self._current):
            return np.zeros(env.world.num_agents, dtype=np.int64)
        return moves_to_actions(self._current[t], self._current[t + 1])


# -- factories (picklable: built again in each worker process) -------------------------------------------


class Factory(Protocol):
    """Builds a policy in whichever process calls it; ``fingerprint`` is what decides its actions (JSON), which a
    resumed evaluation must match. ``evaluation.inference.Inference`` is eval's; ``PolicyFactory`` any other."""

    def __call__(self) -> BatchPolicy: ...

    def fingerprint(self) -> dict: ...


@dataclass(frozen=True)
class PolicyFactory:
    """A module-level function and its keyword arguments (for policies eval's options do not describe, such as
    the expert's replay)."""

    fn: Any
    kwargs: dict = field(default_factory=dict)

    def __call__(self) -> BatchPolicy:
        return self.fn(**self.kwargs)

    def fingerprint(self) -> dict:
        return {"fn": f"{self.fn.__module__}.{self.fn.__qualname__}", "kwargs": self.kwargs}


def build_policy(inference: Inference) -> BatchPolicy:
    """The policy a resolved ``Inference`` describes: a trained model (``model_policy``), PIBT under the shield, or
    greedy shortest-path steps."""
    if inference.policy == "model":
        return model_policy(inference)
    if inference.policy == "pibt":  # shortest-path preferences under the shield (LaCAM with them: 'lacam')
        return named(shielded(DistanceRanker(guide_margin=guide_of(inference)), inference,
                              "PIBT (shortest-path preferences)"), inference)
    return ShortestPathBaseline()


def guide_of(inference: Inference) -> int | None:
    """A resolved inference's guide paths' margin, None for none."""
    return None if inference.guide_margin is None or inference.guide_margin < 0 else inference.guide_margin


def named(stage: Any, inference: Inference) -> Any:
    """A shielded stage whose name ends with its guide paths' margin, where it has guide paths."""
    margin = guide_of(inference)
    if margin is not None:
        stage.name = f"{stage.name}, guide paths +{margin}"
    return stage


def expert_replay_policy(paths: dict[str, np.ndarray]) -> BatchPolicy:
    return ExpertReplay(paths)


def _models(module: str) -> ModuleType:
    """``primalctl.models.<module>``, or a one-line error where torch (or the models package) is not installed."""
    try:
        return importlib.import_module(f"primalctl.models.{module}")
    except ModuleNotFoundError as exc:
        missing = exc.name or "primalctl.models"
        raise EvaluationError(f"the model policy needs {missing}, which is not installed here; "
                              "use --policy pibt or install primalctl with torch") from None


@contextmanager
def _reading(path: Path | None) -> Iterator[None]:
    """Library errors pass; whatever else a corrupt file makes its reader raise becomes one line naming it."""
    try:
        yield
    except PrimalError:
        raise
    except Exception as exc:
        first = (str(exc).splitlines() or [""])[0]
        raise EvaluationError(f"checkpoint {path or '(shipped)'} cannot be loaded ({type(exc).__name__}: {first}); "
                              "give a checkpoint written by `primalctl train`") from None


def _existing(checkpoint: str | Path) -> Path:
    path = Path(checkpoint)
    if not path.is_file():
        raise EvaluationError(f"checkpoint {path} does not exist; give a train run's checkpoint.pt")
    return path


def checkpoint_observation(checkpoint: str | Path) -> ObservationSpec:
    """What a checkpoint's network observes (dimension, view side, prediction maps, heuristic channels), read
    from its observation spec: the values eval takes for the flags left out."""
    path = _existing(checkpoint)
    observation_of = _models("checkpoint").observation_of
    with _reading(path):
        return observation_of(path)


def model_policy(inference: Inference) -> BatchPolicy:
    """The trained model of a resolved ``inference`` (``primalctl.models.policy.load_policy``; no checkpoint: the
    shipped one) under its shield: 'pibt' or 'lacam' (its preferences, distance first: ``DistanceGuided``; the
    search within the budget), or 'none' (its own first choice; refused moves stay, PRIMAL's protocol)."""
    path = _existing(inference.checkpoint) if inference.checkpoint is not None else None
    models = _models("policy")
    acting = models.Acting(sample=inference.sample, temperature=inference.temperature, bf16=inference.bf16)
    with _reading(path):
        model = models.load_policy(path, dim=inference.dim, pred_step=inference.pred_step, device=inference.device,
                                   heuristic=inference.heuristic, view=inference.view, acting=acting)
    if inference.shield == "none":
        return model
    contested = inference.score == "contested" and model.can_focus  # PRIMALc's prediction phase scores everyone
    ranker = DistanceGuided(model, guide_of(inference), contested=contested)
    name = model.name + (", contested agents scored" if contested else "")
    return named(shielded(ranker, inference, name), inference)
