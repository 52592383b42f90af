"""POGEMA's side of ``primalctl bench env``, runnable on its own in a separate environment.

POGEMA 1.4.0 pins pydantic 1.x, so it usually lives in its own virtual environment (``make peers``);
``primalctl bench env --pogema-python PATH`` runs this file with that interpreter and reads its JSON.
It needs only numpy and pogema: random actions, 11x11 view (obs_radius 5), block_both collisions.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time


def measure(agents: int, size: int, density: float, steps: int, repeats: int, seed: int) -> dict:
    import numpy as np
    import pogema
    from pogema import GridConfig, pogema_v0

    cfg = GridConfig(num_agents=agents, size=size, density=density, seed=seed, max_episode_steps=10**9,
                     obs_radius=5, collision_system="block_both", on_target="nothing")
    env = pogema_v0(grid_config=cfg)
    t0 = time.perf_counter()
    env.reset()
    reset_s = time.perf_counter() - t0
    actions = np.random.default_rng(seed).integers(0, 5, size=(steps, agents)).tolist()
    times = []
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        for a in actions:
            env.step(a)
        times.append(time.perf_counter() - t0)
    step_s = statistics.median(times)
    return {"available": True, "version": pogema.__version__, "agent_steps_per_s": agents * steps / step_s,
            "ms_per_step": 1e3 * step_s / steps, "reset_s": reset_s, "repeat_s": times}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    for name, typ in (("agents", int), ("size", int), ("density", float), ("steps", int), ("repeats", int),
                      ("seed", int)):
        p.add_argument(f"--{name}", type=typ, required=True)
    a = p.parse_args()
    print(json.dumps(measure(a.agents, a.size, a.density, a.steps, a.repeats, a.seed)))


if __name__ == "__main__":
    main()
