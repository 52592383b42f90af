"""``primalctl bench env``: agent-steps per second of the environment, beside POGEMA when installed.

Random actions (uniform over the action set, as in POGEMA's own benchmark), full observation: view
channels, goal vector and valid-action mask, no blocking labels; buffers reused (copy_obs=False).
"""

from __future__ import annotations

import json
import platform
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from primalctl import __version__
from primalctl.bench import pogema_peer
from primalctl.bench.timing import median_seconds
from primalctl.core.env import MAPFEnv


def _primalctl_run(dim: int, agents: int, size: int, density: float, steps: int, repeats: int,
                   seed: int) -> dict[str, Any]:
    env = MAPFEnv(dim=dim, num_agents=agents, size=size, density=density, copy_obs=False,
                  max_steps=10**9)
    reset_s, _ = median_seconds(lambda: env.reset(seed=seed), repeats)
    actions = np.random.default_rng(seed).integers(0, 2 * dim + 1, size=(steps, agents))

    def roll() -> None:
        for a in actions:
            env.step(a)

    env.reset(seed=seed)
    step_s, all_s = median_seconds(roll, repeats)
    return {"agent_steps_per_s": agents * steps / step_s, "ms_per_step": 1e3 * step_s / steps,
            "reset_s": reset_s, "repeat_s": all_s}


def _pogema_run(agents: int, size: int, density: float, steps: int, repeats: int, seed: int,
                python: str | None) -> dict[str, Any]:
    """POGEMA in this interpreter if importable, else in ``python`` (another venv) if given."""
    args = dict(agents=agents, size=size, density=density, steps=steps, repeats=repeats, seed=seed)
    if python:
        cmd = [python, str(Path(pogema_peer.__file__))] + [f"--{k}={v}" for k, v in args.items()]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            return {"available": False, "reason": f"{python} could not run POGEMA: {tail}"}
        return json.loads(proc.stdout.strip().splitlines()[-1])
    try:
        import pogema  # noqa: F401
    except ImportError:
        return {"available": False, "reason": "pogema is not installed here; run `make peers` and pass "
                "--pogema-python .venv-peers/bin/python"}
    return pogema_peer.measure(**args)


@dataclass(frozen=True)
class BenchWorld:
    """The random world a benchmark steps in: ``agents`` on a side-``size`` grid of ``dim`` dimensions at
    obstacle ``density``, drawn from ``seed`` (its random actions too)."""

    dim: int = 2
    agents: int = 1000
    size: int = 256
    density: float = 0.2
    seed: int = 0


def run_env_bench(world: BenchWorld = BenchWorld(), steps: int = 100, repeats: int = 5, peers: bool = True,
                  pogema_python: str | None = None) -> dict[str, Any]:
    """Median agent-steps/s over ``repeats`` runs of ``steps`` steps; POGEMA beside it in 2D."""
    dim, agents, size, density, seed = world.dim, world.agents, world.size, world.density, world.seed
    ours = _primalctl_run(dim, agents, size, density, steps, repeats, seed)
    result: dict[str, Any] = {
        "benchmark": "env", "dim": dim, "agents": agents, "size": size, "density": density, "steps": steps,
        "repeats": repeats, "view_size": 11, "primalctl_version": __version__, "python": platform.python_version(),
        "machine": platform.machine(), **ours,
    }
    if peers and dim == 2:
        peer = _pogema_run(agents, size, density, steps, repeats, seed, pogema_python)
        result["pogema"] = peer
        if peer.get("available"):
            result["ratio_vs_pogema"] = ours["agent_steps_per_s"] / peer["agent_steps_per_s"]
    return result
