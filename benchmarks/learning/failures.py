"""How do the agents of failed episodes fail? Reads the trajectories `primalctl eval --save-paths` writes.

For every agent that is not on its goal when a failed episode ends, it looks at the agent's last
``--window`` steps and at who stands beside it at the end:
- motion: "waits" (one cell all along), "oscillates" (two or three cells: back and forth), "moves" (more);
- company: "near an agent on its goal" (an agent that has arrived stands within two moves: the classic
  blocker that never steps aside), "near an agent" (one that has not arrived, e.g. two agents each waiting
  for the other to pass a diagonal corner first), or "alone" (no agent within two moves).
Waiting near an agent is a deadlock of give-way (who yields cannot be told from the observation without
knowing whose goal is whose); oscillating alone is a navigation failure (a dead end or a detour that the
greedy policy does not find), which more agents do not explain.

Each failed episode also gets one kind, from the end state:
- "jam": ``JAM`` (8) or more agents off their goals;
- "trade places": fewer, and one of them stands on the goal of another that is off its goal too (a pair or
  a chain that must pass each other, often in a corridor, which takes a detour or a pocket to undo);
- "way blocked": fewer, and every goal of theirs is free (they cannot get there: agents at home in the way,
  or a detour not found).
Usage: python benchmarks/learning/failures.py PATHS.h5 [PATHS.h5 ...] [--window 30]
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from primalctl.core.pathsfile import count_episodes, read_episode
from primalctl.errors import PrimalError

MOTIONS = ("waits", "oscillates", "moves")
COMPANY = ("near an agent on its goal", "near an agent", "alone")
KINDS = ("jam", "trade places", "way blocked")
JAM = 8


def classify(paths: np.ndarray, goals: np.ndarray, window: int = 30) -> list[tuple[int, str, str]]:
    """(agent, motion, company) for each agent off its goal at the end of ``paths`` (T+1, N, D)."""
    end = paths[-1]
    arrived = (end == goals).all(axis=1)
    out = []
    for i in np.flatnonzero(~arrived):
        cells = len({tuple(c) for c in paths[-window:, i]})
        motion = MOTIONS[0] if cells == 1 else MOTIONS[1] if cells <= 3 else MOTIONS[2]
        dist = np.abs(end - end[i]).sum(axis=1)
        near = (dist >= 1) & (dist <= 2)
        company = COMPANY[0] if (near & arrived).any() else COMPANY[1] if near.any() else COMPANY[2]
        out.append((int(i), motion, company))
    return out


def episode_kind(paths: np.ndarray, goals: np.ndarray) -> str | None:
    """The kind (KINDS) of a failed episode from its end state; None if every agent is on its goal."""
    end = paths[-1]
    off = np.flatnonzero(~(end == goals).all(axis=1))
    if not off.size:
        return None
    if off.size >= JAM:
        return KINDS[0]
    held = (end[off][:, None, :] == goals[off][None, :, :]).all(axis=2)  # [a, b]: off agent a stands on b's goal
    return KINDS[1] if held.any() else KINDS[2]


def tally(files: list[Path], window: int) -> tuple[Counter, Counter, int]:
    """(counts of (motion, company) over the failed episodes' stuck agents, counts of the failed episodes'
    kinds, episodes)."""
    counts: Counter = Counter()
    kinds: Counter = Counter()
    total = 0
    for path in files:
        for k in range(count_episodes(path)):
            ep = read_episode(path, k)
            total += 1
            stuck = classify(ep.paths, ep.world.goals, window)
            if stuck:
                kinds[episode_kind(ep.paths, ep.world.goals)] += 1
                counts.update((m, c) for _, m, c in stuck)
    return counts, kinds, total


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", type=Path)
    ap.add_argument("--window", type=int, default=30, help="last steps looked at (default 30)")
    args = ap.parse_args(argv)
    try:
        counts, kinds, total = tally(args.files, args.window)
    except PrimalError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    n, failed = sum(counts.values()), sum(kinds.values())
    print(f"{failed} of {total} episodes failed; {n} agents off their goals at the end "
          f"(motion over the last {args.window} steps)\n")
    print("| motion | " + " | ".join(COMPANY) + " | all |")
    print("|---|" + "---|" * (len(COMPANY) + 1))
    for m in MOTIONS:
        row = [counts[m, c] for c in COMPANY]
        print(f"| {m} | " + " | ".join(map(str, row)) + f" | {sum(row)} |")
    print("| all | " + " | ".join(str(sum(counts[m, c] for m in MOTIONS)) for c in COMPANY) + f" | {n} |")
    print(f"\nfailed episodes by kind (jam: {JAM} or more agents off their goals)\n")
    print("| " + " | ".join(KINDS) + " |")
    print("|" + "---|" * len(KINDS))
    print("| " + " | ".join(str(kinds[k]) for k in KINDS) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
