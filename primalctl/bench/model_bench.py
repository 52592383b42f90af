"""``primalctl bench train`` and ``primalctl bench eval``: training samples per second, and the time of a
whole environment step with batched inference for a thousand agents (medians over repeats)."""

from __future__ import annotations

import platform
import statistics
import time
from dataclasses import dataclass
from pathlib import Path
from tempfile import TemporaryDirectory
from typing import Any

import numpy as np
import torch
from torch.utils.flop_counter import FlopCounterMode

from primalctl import __version__
from primalctl.config import load_config
from primalctl.core.env import MAPFEnv
from primalctl.core.generators import random_world
from primalctl.models.checkpoint import spec_of
from primalctl.models.config import ModelConfig, TrainConfig
from primalctl.models.network import PrimalNet, build_network, count_parameters
from primalctl.models.policy import ModelPolicy, native_bf16
from primalctl.models.trainer import Trainer, pick_device
from primalctl.planning.shield import PibtShield
from primalctl.planning.shielded import DistanceGuided

TRAIN_CASES = [(dim, preset, pred) for dim in (2, 3) for preset in ("small", "paper") for pred in (0, 2)]


def _meta(device: torch.device) -> dict[str, Any]:
    return {"primalctl_version": __version__, "torch": torch.__version__, "device": str(device),
            "torch_threads": torch.get_num_threads(), "machine": platform.machine(),
            "gpu": torch.cuda.get_device_name(0) if device.type == "cuda" else None}


def train_case(dim: int, preset: str, pred: int, device: str, updates: int, quick: bool) -> dict[str, Any]:
    heavy = preset == "paper" and dim == 3 and not str(device).startswith("cuda")
    workers, agents, rollout = (1, 4, 4) if (heavy or quick) else (4, 8, 32)
    cfg = load_config(TrainConfig, {
        "dim": dim, "pred_step": pred, "model": {"preset": preset}, "workers": workers, "rollout": rollout,
        "il_prob": 0.0, "world": {"distribution": "uniform", "size": 20 if dim == 2 else 10, "density": 0.1,
                                  "agents": agents}})
    with TemporaryDirectory() as tmp:
        trainer = Trainer(cfg, Path(tmp), device=device, logs=False)
        trainer.update()  # warm-up
        rates = []
        for _ in range(max(1, updates)):
            rates.append(trainer.update()["samples_per_s"])
        ceiling = gradient_ceiling(trainer.net, rollout, workers * agents, trainer.device, max(1, updates))
    return {"dim": dim, "preset": preset, "pred_step": pred, "workers": workers, "agents": agents,
            "rollout": rollout, "samples_per_s": statistics.median(rates), "repeats": rates, **ceiling}


def gradient_ceiling(net: PrimalNet, steps: int, batch: int, device: torch.device, repeats: int) -> dict[str, float]:
    """What the gradient step alone costs: the network's forward and backward over a (steps, batch) sequence
    like an update's (random inputs; the cost does not depend on them), its FLOPs per sample (counted by
    torch's FlopCounterMode), the samples per second it runs at (median of ``repeats``; the ceiling of a whole
    update, which also collects the rollout) and the GFLOP/s that is."""
    spec = net.spec
    view = torch.rand(steps, batch, spec.channels, *(spec.view_size,) * spec.dim, device=device)
    goal = torch.rand(steps, batch, spec.goal_size, device=device)
    state = net.initial_state(batch, device)

    def once() -> None:
        out = net.forward_sequence(view, goal, state)
        (out.logits.sum() + out.value.sum() + out.blocking.sum()).backward()

    with FlopCounterMode(display=False) as counter:
        once()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        once()
        if device.type == "cuda":
            torch.cuda.synchronize()
        times.append(time.perf_counter() - t0)
    net.zero_grad(set_to_none=True)
    seconds, flops = statistics.median(times), counter.get_total_flops()
    return {"mflop_per_sample": flops / (steps * batch) / 1e6, "gradient_samples_per_s": steps * batch / seconds,
            "gradient_gflops": flops / seconds / 1e9}


def matmul_gflops(device: torch.device, n: int = 2048, repeats: int = 5) -> float:
    """This machine's dense float32 matrix-product rate (GFLOP/s, best of ``repeats``): the peak the network's
    convolutions are measured against."""
    a = torch.rand(n, n, device=device)
    best = float("inf")
    for _ in range(repeats + 1):
        t0 = time.perf_counter()
        a @ a
        if device.type == "cuda":
            torch.cuda.synchronize()
        best = min(best, time.perf_counter() - t0)
    return 2 * n**3 / best / 1e9


def run_train_bench(device: str = "cpu", updates: int = 3, quick: bool = False,
                    cases: list[tuple[int, str, int]] | None = None) -> dict[str, Any]:
    dev = pick_device(device)
    rows = [train_case(d, p, k, str(dev), updates, quick) for d, p, k in (cases or TRAIN_CASES)]
    return {"benchmark": "train", **_meta(dev), "matmul_gflops": matmul_gflops(dev), "cases": rows}


@dataclass(frozen=True)
class EvalCase:
    """What ``bench eval`` times: a randomly initialised network (``preset``, PRIMALc's ``pred_step``, the
    heuristic channels, the view side: None the config's default) at float32 or ``bf16``, under the PIBT shield
    or not (``shield``)."""

    dim: int
    preset: str
    pred_step: int
    heuristic: bool = False
    shield: bool = False
    view: int | None = None
    bf16: bool = False


def eval_case(case: EvalCase, agents: int, size: int, density: float, steps: int, device: torch.device,
              seed: int = 0) -> dict[str, Any]:
    """One whole environment step per timing: the network's preferences (or actions), the PIBT shield turning
    them into moves when ``case.shield`` (timed on its own), and the environment's step with its observations.
    Every agent is encoded in every step (the worst case; ``eval`` encodes only agents whose view changed)."""
    dim, preset, pred, heuristic, shield, view, bf16 = (case.dim, case.preset, case.pred_step, case.heuristic,
                                                        case.shield, case.view, case.bf16)
    cfg = load_config(TrainConfig, {"dim": dim, "pred_step": pred, "model": {"preset": preset},
                                    "world": {"heuristic": heuristic, **({"view_size": view} if view else {})}})
    net = build_network(spec_of(cfg), ModelConfig(preset))
    policy = ModelPolicy(net, cfg, device, bf16=bf16)
    ranker, guard = DistanceGuided(policy), PibtShield(seed)
    world = random_world(np.random.default_rng(seed), dim, size, density, agents)
    env = MAPFEnv(world=world, copy_obs=False, max_steps=10**6, **policy.spec.env_kwargs())  # what the network observes
    t_reset = time.perf_counter()
    obs, info = env.reset(options={"world": world})
    if shield:
        env.goal_distances()  # the shield's distance tables: part of the reset, like the heuristic channels'
    t_reset = time.perf_counter() - t_reset
    policy.reset(env)
    guard.reset(env)
    times, act_times, shield_times = [], [], []
    for _ in range(steps + 1):
        policy.actor.cache.clear()  # time the worst step, every agent's view changed (eval encodes only those)
        t0 = time.perf_counter()
        if shield:
            prefs = ranker.preferences(env, obs, info)
            t1 = time.perf_counter()
            actions = guard(env, prefs)
        else:
            actions = policy.act(env, obs, info)
            t1 = time.perf_counter()
            actions = np.where(info["valid_actions"][np.arange(agents), actions], actions, 0)
        t2 = time.perf_counter()
        obs, _, _, _, info = env.step(actions)
        times.append(time.perf_counter() - t0)
        act_times.append(t1 - t0)
        shield_times.append(t2 - t1)
    times, act_times, shield_times = times[1:], act_times[1:], shield_times[1:]  # the first step warms up
    return {"dim": dim, "preset": preset, "pred_step": pred, "heuristic": heuristic, "view": cfg.world.view_size,
            "precision": "bf16" if bf16 else "fp32", "shield": "pibt" if shield else "none", "agents": agents,
            "world": f"{size}^{dim} d{density}", "parameters": count_parameters(net),
            "ms_per_step": 1e3 * statistics.median(times), "inference_ms": 1e3 * statistics.median(act_times),
            "shield_ms": 1e3 * statistics.median(shield_times) if shield else None,
            "reset_ms": 1e3 * t_reset, "steps": steps}


def run_eval_bench(device: str = "cpu", agents: int = 1000, steps: int = 10, quick: bool = False) -> dict[str, Any]:
    dev = pick_device(device)
    # (dim, preset, pred_step, heuristic channels, shield): the small models with PRIMAL's observation and with the
    # heuristic channels (world.heuristic), unshielded and under the PIBT shield, the paper-sized networks unshielded;
    # the last field: the view side, None for the config's default (11, the paper's; the shipped 3D models see 7^3)
    cases = [(2, "small", 0, False, False, None), (2, "small", 0, False, True, None),
             (2, "small", 2, False, True, None), (2, "small", 0, True, False, None), (2, "small", 0, True, True, None),
             (2, "small", 2, True, True, None), (2, "paper", 0, False, False, None),
             (2, "paper", 2, False, False, None),
             (3, "small", 0, False, False, None), (3, "small", 0, False, True, None),
             (3, "small", 2, False, True, None), (3, "small", 0, True, True, None), (3, "small", 2, True, True, None),
             (3, "small", 0, True, True, 7)]
    if quick:
        cases = cases[:2]
    bf16_ok = dev.type == "cuda" or native_bf16("cpu")  # bf16 rows on any GPU, and on CPUs that run it natively
    rows = []
    for dim, preset, pred, heuristic, shield, view in cases:
        size, density = (160, 0.0) if dim == 2 else (32, 0.1)
        for bf16 in (False, True) if bf16_ok else (False,):
            rows.append(eval_case(EvalCase(dim, preset, pred, heuristic, shield, view, bf16), agents, size, density,
                                  steps, dev))
    return {"benchmark": "eval", **_meta(dev), "cases": rows,
            "budget_ms": {"small_pred0": 50, "small_pred2": 150, "shield": 5}}
