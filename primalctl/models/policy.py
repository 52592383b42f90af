"""Trained networks as team policies for evaluation: batched inference for every agent at once.

``load_policy`` loads a ``train`` checkpoint, or the shipped model for the requested dimension and
pred_step; ``ModelPolicy`` follows the evaluation's BatchPolicy protocol (reset(env), act(env, obs, info)).
Greedy actions by default (over all actions: an invalid choice is the evaluation's to count and replace);
``sample`` draws from the policy instead (at a ``temperature``), from a random stream that each episode seeds from
the policy's ``seed`` and its world, so that an episode's draws do not depend on which episodes ran before it in the
same process (``eval --workers`` gives the results of one process). PRIMALc runs its prediction phase before every step.
``hold_goal`` R (not in PRIMAL; 0: off) keeps an agent that is on its goal there unless an agent not yet on
its goal stands within R cells of it; ``give_way`` K (not in PRIMAL; 0: off) makes an agent on its goal step off
when a neighbour that has not come closer to its own goal for K steps would be closer there, or (``give_way_reach``
R > 1) when it stands on that agent's shortest path up to R moves ahead; ``give_way_stay_off`` S keeps an agent that
gave way from stepping back into the cell it left for S steps; ``detour`` K (not in PRIMAL; 0: off; needs heuristic
channels) gives an agent that has not come closer to its goal for K steps a shortest path around the agents on their
goals in its way (on its shortest path, as far ahead as its view reaches), when its goal stays reachable within
DETOUR_EXTRA more moves: its heuristic channels show the detour until it reaches its goal or makes no progress on it
for 2K steps (docs/evaluation.md).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import torch

from primalctl.core.env import MAPFEnv
from primalctl.core.grid import near_any
from primalctl.core.observation import ObservationSpec
from primalctl.errors import ConfigError
from primalctl.models.actor import TeamActor
from primalctl.models.checkpoint import CheckpointError, network_from, read_checkpoint
from primalctl.models.config import TrainConfig
from primalctl.models.network import PrimalNet
from primalctl.models.prediction import action_offsets, select_actions
from primalctl.models.trainer import pick_device
from primalctl.shipped import shipped_model_path

DETOUR_EXTRA = 30  # the longest detour taken: this many moves more than the shortest path ignoring agents


class ModelPolicy:
    def __init__(self, net: PrimalNet, cfg: TrainConfig, device: torch.device, sample: bool = False,
                 source: str = "", seed: int = 0, bf16: bool = False, temperature: float = 1.0,
                 hold_goal: int = 0, give_way: int = 0, give_way_reach: int = 1, give_way_stay_off: int = 0,
                 detour: int = 0) -> None:
        if not temperature > 0:
            raise ConfigError(f"temperature {temperature} must be above 0 (1: the policy's own probabilities)")
        if hold_goal < 0:
            raise ConfigError(f"hold_goal {hold_goal} must be 0 (off) or a radius in cells")
        if give_way < 0:
            raise ConfigError(f"give_way {give_way} must be 0 (off) or a number of steps")
        if give_way_reach < 1:
            raise ConfigError(f"give_way_reach {give_way_reach} must be 1 (neighbours) or more moves along the path")
        if give_way_stay_off < 0:
            raise ConfigError(f"give_way_stay_off {give_way_stay_off} must be 0 (off) or a number of steps")
        if detour < 0:
            raise ConfigError(f"detour {detour} must be 0 (off) or a number of steps")
        if detour and not net.spec.heuristic:
            raise ConfigError("detours are shown in the heuristic channels, and this network observes none; "
                              "use a model trained with heuristic channels (eval --heuristic)")
        self.net = net.to(device).eval()
        self.cfg = cfg
        self.spec: ObservationSpec = net.spec
        self.sample = sample
        self.temperature = temperature
        self.hold_goal = hold_goal
        self.give_way = give_way
        self.give_way_reach = give_way_reach
        self.give_way_stay_off = give_way_stay_off
        self.detour = detour
        self._detouring = None  # per agent: it follows a detour (set by reset)
        self._best = self._since = None  # per agent: its closest distance to its goal yet, and steps since then
        self._left = self._off_for = None  # per agent: the cell it gave way from, and steps it must stay off it
        # (all four set by reset)
        self.source = source
        self.seed = seed
        self.actor = TeamActor(self.net, cfg.pred_step, cfg.prediction, device, seed=seed, bf16=bf16)
        self.state = None
        extra = " + heuristic channels" if self.spec.heuristic else ""
        how = "" if not sample else ", sampled" if temperature == 1.0 else f", sampled at temperature {temperature:g}"
        hold = f", holding goals within {hold_goal}" if hold_goal else ""
        if give_way:
            hold += f", giving way to agents stuck {give_way} steps"
            hold += f" up to {give_way_reach} moves ahead" if give_way_reach > 1 else ""
            hold += f", staying off {give_way_stay_off} steps" if give_way_stay_off else ""
        hold += f", detouring after {detour} steps stuck" if detour else ""
        self.name = ("PRIMALc" if cfg.pred_step else "PRIMAL") + extra + f" ({Path(source).name or 'model'}{how}{hold})"

    def env_kwargs(self) -> dict:
        """Keywords for MAPFEnv that match what the network was trained on."""
        return {"view_size": self.spec.view_size, "pred_steps": self.spec.pred_steps, "heuristic": self.spec.heuristic,
                "neighbour_goals": self.spec.neighbour_goals}

    def reset(self, env: MAPFEnv) -> None:
        if env.spec_obs != self.spec:
            raise ConfigError(f"the environment observes {env.spec_obs}, the network expects {self.spec}; "
                              "make the environment with policy.env_kwargs()")
        self.actor.forget(env)
        self.actor.generator.manual_seed(episode_seed(self.seed, env))
        self.state = self.actor.initial_state(env.config.num_agents)
        n = env.config.num_agents
        if self.give_way or self.detour:  # counted from the starts: the first step is one without a new closest one
            self._best = env.goal_distances()[np.arange(n), env.occ.cells].copy()
            self._since = np.zeros(n, dtype=np.int64)
        self._left, self._off_for = np.full(n, -1, dtype=np.int64), np.zeros(n, dtype=np.int64)
        self._detouring = np.zeros(n, dtype=bool)

    @torch.inference_mode()
    def act(self, env: MAPFEnv, obs: dict | None = None, info: dict | None = None) -> np.ndarray:
        if self.give_way or self.detour:
            self._count(env)
        if self.detour:
            self._reroute(env)
        step = self.actor.step([env], self.state, sample=self.sample, valid_only=False, temperature=self.temperature)
        self.state = step.out.state
        actions = step.actions
        if not (self.hold_goal or self.give_way):
            return actions
        actions = actions.copy()
        if self.hold_goal:
            actions[self.held(env)] = 0
        if self.give_way:
            if self.give_way_stay_off:
                self._stay_off(env, actions)
            movers = np.flatnonzero(self.giving_way(env) & step.valid[:, 1:].any(axis=1))
            if movers.size:
                logits = step.out.logits.float()[torch.from_numpy(movers).to(step.out.logits.device)]
                moves = torch.from_numpy(step.valid[movers]).to(logits.device)
                moves[:, 0] = False  # anything but staying
                actions[movers] = select_actions(logits, moves, greedy=not self.sample, generator=self.actor.generator,
                                                 temperature=self.temperature).cpu().numpy()
                if self.give_way_stay_off:
                    self._left[movers] = env.occ.cells[movers]
                    self._off_for[movers] = self.give_way_stay_off
        return actions

    def _count(self, env: MAPFEnv) -> None:
        """Per agent, its closest distance to its goal yet and the steps since it came closer (once per step)."""
        here = env.goal_distances()[np.arange(env.config.num_agents), env.occ.cells]
        closer = here < self._best
        np.minimum(self._best, here, out=self._best)
        self._since = np.where(closer | (here == 0), 0, self._since + 1)

    def _restart(self, env: MAPFEnv, agent: int) -> None:
        """Count ``agent``'s progress afresh on the field it has now."""
        self._best[agent] = env.goal_distances()[agent, env.occ.cells[agent]]
        self._since[agent] = 0

    def _reroute(self, env: MAPFEnv) -> None:
        """End detours that reached their goals or made no progress for 2K steps, and try one (every K steps)
        for each agent stuck K steps: around the agents on their goals on its shortest path, up to its view
        radius moves ahead."""
        on_goal, k = env.on_goal, self.detour
        for i in np.flatnonzero(self._detouring & (on_goal | (self._since >= 2 * k))):
            env.reroute(int(i))
            self._detouring[i] = False
            self._restart(env, int(i))
        tries = np.flatnonzero(~self._detouring & ~on_goal & (self._since >= k) & (self._since % k == 0))
        if not tries.size:
            return
        cells, dist, who = env.occ.cells, env.goal_distances(), env.occ.occ.ravel()
        offsets = action_offsets(env)[1:]
        ahead = _path_ahead(dist, tries, cells[tries], offsets, self.spec.view_size // 2)
        occupant = who[ahead] - 1  # -1: nobody there
        in_way = np.where((occupant >= 0) & on_goal[occupant], ahead, -1)
        for i, walls in zip(tries, in_way, strict=True):
            walls = np.unique(walls[walls >= 0])  # the path stays on the goal once there
            limit = int(dist[i, cells[i]]) + DETOUR_EXTRA
            if walls.size and env.reroute(int(i), walls, limit=limit):
                self._detouring[i] = True
                self._restart(env, int(i))

    def _stay_off(self, env: MAPFEnv, actions: np.ndarray) -> None:
        """Agents that gave way in the last ``give_way_stay_off`` steps stay instead of stepping back (in place)."""
        off = self._off_for > 0
        back = off & (env.occ.cells + action_offsets(env)[actions] == self._left)
        actions[back] = 0
        self._off_for[off] -= 1

    def held(self, env: MAPFEnv) -> np.ndarray:
        """(N,) bool: agents on their goals with no agent that is not on its goal within ``hold_goal`` cells."""
        on_goal = env.on_goal
        return on_goal & ~near_any(env.world.obstacles.shape, env.positions, ~on_goal, self.hold_goal)

    def giving_way(self, env: MAPFEnv) -> np.ndarray:
        """(N,) bool: agents on their goals beside an agent that is stuck (no new closest distance to its goal for
        ``give_way`` steps) and that would be closer to its goal in their cell, or (``give_way_reach`` R > 1) that
        stand on its shortest path up to R moves ahead (counts from ``_count``, this step)."""
        cells = env.occ.cells
        dist = env.goal_distances()
        here = dist[np.arange(len(cells)), cells]
        stuck = np.flatnonzero(self._since >= self.give_way)
        out = np.zeros(len(cells), dtype=bool)
        if stuck.size:
            offsets = action_offsets(env)[1:]
            who = env.occ.occ.ravel()  # agent index + 1 per cell, 0: nobody
            beside = cells[stuck, None] + offsets[None, :]  # (S, A - 1) neighbouring cells
            occupant = who[beside] - 1  # -1: nobody there
            better = dist[stuck[:, None], beside] < here[stuck, None]  # (unreachable cells: -1, nobody there)
            out[occupant[(occupant >= 0) & better]] = True
            if self.give_way_reach > 1:  # along its shortest path (the first cell is a closer neighbour, above)
                occupant = who[_path_ahead(dist, stuck, cells[stuck], offsets, self.give_way_reach)] - 1
                out[occupant[occupant >= 0]] = True
        return out & env.on_goal


def _downhill(dist: np.ndarray, agents: np.ndarray, cells: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """(S,) the next cell on each agent's shortest path to its goal from ``cells`` (the first neighbour of least
    distance; the cell itself where none is closer, e.g. on the goal)."""
    nb = cells[:, None] + offsets[None, :]
    d = dist[agents[:, None], nb].astype(np.int64)
    d[d < 0] = np.iinfo(np.int64).max  # obstacles and unreachable cells
    k = d.argmin(axis=1)
    closer = d[np.arange(len(cells)), k] < dist[agents, cells]
    return np.where(closer, nb[np.arange(len(cells)), k], cells)


def _path_ahead(dist: np.ndarray, agents: np.ndarray, cells: np.ndarray, offsets: np.ndarray,
                steps: int) -> np.ndarray:
    """(S, steps) the next ``steps`` cells on each agent's shortest path from ``cells`` (``_downhill`` repeated;
    the goal repeats once reached)."""
    out = np.empty((len(cells), steps), dtype=np.int64)
    for step in range(steps):
        cells = out[:, step] = _downhill(dist, agents, cells, offsets)
    return out


def episode_seed(seed: int, env: MAPFEnv) -> int:
    """A 63-bit seed for one episode's draws: ``seed`` mixed with the world (obstacles, starts, goals)."""
    world = env.world
    h = hashlib.blake2b(np.int64(seed).tobytes(), digest_size=8)
    for part, dtype in ((world.obstacles, np.bool_), (world.starts, np.int64), (world.goals, np.int64)):
        a = np.ascontiguousarray(part, dtype=dtype)
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return int.from_bytes(h.digest(), "little") >> 1


def load_policy(checkpoint: Path | None, *, dim: int, pred_step: int, device: str = "auto",
                sample: bool = False, bf16: bool = False, heuristic: bool = False,
                temperature: float = 1.0, hold_goal: int = 0, give_way: int = 0, give_way_reach: int = 1,
                give_way_stay_off: int = 0, detour: int = 0) -> ModelPolicy:
    """The policy of a checkpoint (checked against dim and pred_step), or the shipped model (``heuristic``:
    the one trained with heuristic channels); ``bf16`` runs the network under bfloat16 autocast (faster on
    CPUs with bf16 support and on GPUs). With a checkpoint, ``heuristic`` insists that it observes them.
    ``temperature`` scales the logits of sampled actions (``sample``); ``hold_goal``, ``give_way``, ``detour``: see
    the module."""
    if checkpoint is None:
        path = shipped_model_path(dim, pred_step, heuristic)
        if not path.is_file():
            shipped = sorted(p.stem for p in path.parent.glob("*.pt")) if path.parent.is_dir() else []
            with_h = " with heuristic channels" if heuristic else ""
            raise CheckpointError(f"primalctl ships no model for {dim}D with pred_step {pred_step}{with_h} (shipped: "
                                  f"{', '.join(shipped) or 'none yet'}); train one and pass --checkpoint "
                                  "RUN/checkpoint.pt")
    else:
        path = Path(checkpoint)
    payload = read_checkpoint(path)
    net, cfg = network_from(payload, dim=dim, pred_step=pred_step, what=str(path))
    if heuristic and not net.spec.heuristic:
        raise CheckpointError(f"{path} was trained without heuristic channels (world.heuristic); "
                              "drop --heuristic, or give a checkpoint trained with them")
    return ModelPolicy(net, cfg, pick_device(device), sample=sample, source=str(path), bf16=bf16,
                       temperature=temperature, hold_goal=hold_goal, give_way=give_way, give_way_reach=give_way_reach,
                       give_way_stay_off=give_way_stay_off, detour=detour)
