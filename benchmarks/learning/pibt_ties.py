"""How much of PIBT's strength in crowds comes from drawing its ties at random? PIBT run alone, one step at a time.

Every agent ranks its moves by the distance of their cells to its goal; PIBT (``planning.shield.PibtShield``: its
priorities, LaCAM3's swap) turns the ranks into one collision-free joint move a step, and the environment applies
it under the collision system given (``block_both``: simultaneous moves; ``sequential``: PRIMAL's test, one agent
at a time in index order, so a move into a cell an agent of higher index leaves this step is refused). Only the
order of moves equally near the goal (the ties) differs between the modes:

  random    drawn afresh at every step (PIBT's own; `primalctl eval --policy pibt --shield pibt` draws so too)
  action    action order, the same at every step (what a deterministic policy that only knows the distances does)
  occupied  free cells before cells another agent stands on, then action order (deterministic, seen in the view)
  phase     action order rotated by (step + agent index) mod the number of actions: deterministic, but each agent
            at each step breaks ties its own way
  clock     action order rotated by the step count alone (``models.rollout.clock_ties``), the same for every agent
  labels    not this script's PIBT but DAgger's `dagger_expert: pibt` labels acted on (``rollout.ExpertLabeller``:
            clock ties, priorities kept by the environment, ties among them by index)

A decentralised greedy policy that imitates a one-step expert can at best do what that expert does when every
agent acts on it step by step; `--shield none` (argmax, sequential) is such a policy.

Usage: python benchmarks/learning/pibt_ties.py [--episodes 20] [--seed 5150] [--cells 10/0.2/16 20/0.2/64/4242 ...]
       [--modes random action occupied phase clock labels] [--collision block_both sequential] [--dim 3]
(a cell's optional fourth field is its worlds' seed in place of --seed; with --dim 3 a cell's side is a cube's)
"""

from __future__ import annotations

import argparse

import numpy as np

from primalctl.core.env import MAPFEnv
from primalctl.core.world import step_limit
from primalctl.evaluation.cells import generated_cell
from primalctl.models.rollout import ExpertLabeller, clock_ties
from primalctl.planning.shield import PibtShield, move_distances

MODES = ("random", "action", "occupied", "phase", "clock", "labels")


def tie_keys(env: MAPFEnv, mode: str, t: int, rng: np.random.Generator) -> np.ndarray:
    """(N, A) keys in [0, 0.5) added to the moves' distances (whole numbers): they order only the ties."""
    n, a = env.config.num_agents, env.spec_obs.num_actions
    if mode == "random":
        return 0.5 * rng.random((n, a))
    if mode == "action":
        return np.zeros((n, a))
    if mode == "occupied":
        targets = env.occ.cells[:, None] + env.grid.action_offsets()[None, :]
        taken = (env.occ.occ.ravel()[targets] > 0) & (np.arange(a) > 0)[None, :]
        return 0.25 * taken
    if mode == "phase":
        return 0.49 * ((np.arange(a)[None, :] + t + np.arange(n)[:, None]) % a) / a
    if mode == "clock":
        return np.broadcast_to(clock_ties(a, t), (n, a))
    raise ValueError(f"tie mode {mode!r} is not one of {', '.join(MODES)}")


def solved(world, mode: str, collision: str, seed: int) -> bool:
    labels = mode == "labels"
    env = MAPFEnv(world=world, view_size=3, collision_system=collision, max_steps=step_limit(world.obstacles.shape),
                  priority=labels, clock=5 if labels else 0)
    _, info = env.reset()
    if labels:
        expert = ExpertLabeller(1.0, 1.0, kind="pibt")
        for _ in range(env.config.max_steps):
            _, _, done, truncated, info = env.step(expert.label(env, info["valid_actions"]))
            if done or truncated:
                return bool(done)
        return False
    shield = PibtShield(seed)
    shield.reset(env)
    rng = np.random.default_rng(seed)
    for t in range(env.config.max_steps):
        prefs = np.argsort(move_distances(env) + tie_keys(env, mode, t, rng), axis=1, kind="stable")
        _, _, done, truncated, _ = env.step(shield(env, prefs))
        if done or truncated:
            return bool(done)
    return False


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--dim", type=int, default=2, choices=[2, 3], help="2D worlds, or 3D cubes (eval --dim 3's)")
    ap.add_argument("--seed", type=int, default=5150, help="the worlds' seed: eval --seed's worlds of each cell")
    ap.add_argument("--cells", nargs="+", default=["10/0.2/16", "10/0.2/32", "20/0.2/64", "40/0.2/64", "10/0.3/8"])
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES)
    ap.add_argument("--collision", nargs="+", default=["block_both", "sequential"],
                    choices=["block_both", "sequential"])
    args = ap.parse_args()
    cells = [(c.split("/") + [str(args.seed)])[:4] for c in args.cells]
    print("solved of", args.episodes, "per cell:", " ".join(args.cells))
    for collision in args.collision:
        for mode in args.modes:
            row = []
            for side, density, agents, seed in cells:
                cell = generated_cell(args.dim, int(side), float(density), int(agents), args.episodes, int(seed))
                worlds = cell.worlds
                row.append(sum(solved(w, mode, collision, int(seed) + k) for k, w in enumerate(worlds)))
            mean = 100 * np.mean(row) / args.episodes
            print(f"{collision:10s} {mode:8s} {' '.join(f'{r:3d}' for r in row)}  mean {mean:.0f}%", flush=True)


if __name__ == "__main__":
    main()
