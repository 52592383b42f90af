"""Team policies for evaluation: the ``BatchPolicy`` protocol and two scripted policies.

A ``BatchPolicy`` acts for the whole team at once: ``reset(env)`` starts an episode on a ``MAPFEnv`` and
``act(env, obs, info)`` returns an (N,) int array of actions. Greedy or sampled actions are the policy's
business. The runner replaces actions that ``info["valid_actions"]`` forbids by stay and counts them
(paper 5.2), unless the policy sets ``replace_invalid = False``: a scripted policy that plans under the
collision model itself (``ExpertReplay``), whose "follow the agent ahead" moves the stricter mask forbids.

Worker processes cannot share a policy object, so evaluation passes a ``PolicyFactory`` (a module-level
function and its keyword arguments, both picklable) and each worker builds its own policy.
"""

from __future__ import annotations

import hashlib
import importlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any, Protocol, runtime_checkable

import numpy as np

from primalctl.core.baselines import ShortestPathPolicy
from primalctl.core.env import MAPFEnv
from primalctl.core.grid import action_deltas
from primalctl.core.lacam import SearchBudget
from primalctl.core.observation import ObservationSpec
from primalctl.core.shield import DistanceRanker
from primalctl.core.world import World
from primalctl.errors import PrimalError
from primalctl.evaluation.errors import EvaluationError
from primalctl.evaluation.shielded import DistanceGuided, shielded
from primalctl.shipped import shipped_model_path


@runtime_checkable
class BatchPolicy(Protocol):
    """Actions for a whole team per call (optional attribute ``replace_invalid: bool``, default True)."""

    name: str

    def reset(self, env: MAPFEnv) -> None:
        """Start a new episode on ``env`` (already reset on its world)."""

    def act(self, env: MAPFEnv, obs: dict, info: dict) -> np.ndarray:
        """(N,) int actions for every agent, given the observation and info of the last step."""


class ShortestPathBaseline:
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
    """A fingerprint of a world's obstacles, starts and goals (to look up its expert paths)."""
    digest = hashlib.sha1()
    for arr in (world.obstacles, world.starts, world.goals):
        digest.update(str(arr.shape).encode())
        digest.update(np.ascontiguousarray(arr).tobytes())
    return digest.hexdigest()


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
class ExpertReplay:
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


# -- factories (picklable: a module-level function and its keyword arguments) -----------------------------


@dataclass(frozen=True)
class PolicyFactory:
    """Builds a policy in whichever process calls it."""

    fn: Any
    kwargs: dict = field(default_factory=dict)

    def __call__(self) -> BatchPolicy:
        return self.fn(**self.kwargs)

    def fingerprint(self) -> dict:
        """What decides this policy's actions: its function, its options, and for a model the checkpoint's
        (or the shipped model's) content hash (for ``journal``: a resumed evaluation must be the same one)."""
        from primalctl.evaluation.journal import file_digest

        kwargs = dict(self.kwargs)
        budget = kwargs.pop("budget", None)
        if budget is not None:  # eval's options, the time limit only when given: older journals keep their key
            kwargs["lacam_nodes"] = budget.nodes
            if budget.seconds is not None:
                kwargs["time_limit"] = budget.seconds
        if self.fn is model_policy:
            path = kwargs.get("checkpoint")
            if path is None:
                path = shipped_model_path(kwargs["dim"], kwargs["pred_step"], kwargs.get("heuristic", False),
                                          kwargs.get("view"))
            kwargs["checkpoint"] = file_digest(Path(path)) if Path(path).is_file() else str(path)
        return {"fn": f"{self.fn.__module__}.{self.fn.__qualname__}", "kwargs": kwargs}


def shortest_path_policy() -> BatchPolicy:
    return ShortestPathBaseline()


def pibt_policy(shield: str = "lacam", budget: SearchBudget = SearchBudget(), lacam_refine: int = 0) -> BatchPolicy:
    """PIBT: shortest-path preferences under the collision shield, no network (LaCAM with them: 'lacam')."""
    return shielded(DistanceRanker(), shield, budget, "PIBT (shortest-path preferences)", lacam_refine)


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


def model_policy(checkpoint: str | None, dim: int, pred_step: int, device: str, sample: bool,
                 bf16: bool = False, heuristic: bool = False, temperature: float = 1.0, shield: str = "lacam",
                 budget: SearchBudget = SearchBudget(), lacam_refine: int = 0, view: int | None = None) -> BatchPolicy:
    """The trained model (``primalctl.models.policy.load_policy``; checkpoint None: the shipped one, ``heuristic``:
    the one with heuristic channels) under ``shield``: 'pibt' or 'lacam' (its preferences, distance first:
    ``DistanceGuided``; the search within ``budget``), or 'none' (its own first choice; refused moves stay, PRIMAL's
    protocol)."""
    path = _existing(checkpoint) if checkpoint is not None else None
    load_policy = _models("policy").load_policy
    with _reading(path):
        model = load_policy(path, dim=dim, pred_step=pred_step, device=device, sample=sample, bf16=bf16,
                            heuristic=heuristic, temperature=temperature, view=view)
    if shield == "none":
        return model
    return shielded(DistanceGuided(model), shield, budget, model.name, lacam_refine)


POLICIES = {"model": model_policy, "pibt": pibt_policy, "shortest-path": shortest_path_policy}


def policy_factory(kind: str, **kwargs: Any) -> PolicyFactory:
    """The factory of ``--policy KIND`` (``model`` takes checkpoint, dim, pred_step, device, sample, bf16,
    heuristic, temperature, shield, budget (a ``core.lacam.SearchBudget``), lacam_refine, view; ``pibt`` shield,
    budget and lacam_refine; ``shortest-path`` nothing)."""
    if kind not in POLICIES:
        raise EvaluationError(f"policy {kind!r} is not one of {', '.join(POLICIES)}")
    keys = {"model": None, "pibt": ("shield", "budget", "lacam_refine"), "shortest-path": ()}[kind]
    return PolicyFactory(POLICIES[kind], kwargs if keys is None else {k: kwargs[k] for k in keys if k in kwargs})
