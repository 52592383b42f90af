"""An independent brute-force oracle for the expert's tests: exact A* over joint states in pure Python.

It shares nothing with the planner: its own BFS, its own mirror of the collision model (no two agents in
one cell, no swaps, no rotation cycles of three or more, following allowed) and its own cost
bookkeeping: each step, an agent standing on its goal may declare itself finished (it then never moves
again and pays nothing more); every unfinished agent pays 1 per step. That is primalctl's sum of costs.
"""

from __future__ import annotations

import heapq
import itertools
from collections import deque

import numpy as np
import pytest


def bfs(obstacles: np.ndarray, goal: tuple[int, ...]) -> dict[tuple[int, ...], int]:
    dist = {goal: 0}
    queue = deque([goal])
    while queue:
        cell = queue.popleft()
        for nb in neighbours(obstacles, cell):
            if nb not in dist:
                dist[nb] = dist[cell] + 1
                queue.append(nb)
    return dist


def neighbours(obstacles: np.ndarray, cell: tuple[int, ...]) -> list[tuple[int, ...]]:
    out = []
    for axis in range(obstacles.ndim):
        for step in (1, -1):
            nb = list(cell)
            nb[axis] += step
            if 0 <= nb[axis] < obstacles.shape[axis] and not obstacles[tuple(nb)]:
                out.append(tuple(nb))
    return out


def legal_move(src: tuple, dst: tuple) -> bool:
    """The collision model, mirrored: one joint move from cells ``src`` to cells ``dst``."""
    n = len(src)
    if len(set(dst)) < n:
        return False
    at = {cell: i for i, cell in enumerate(src)}
    for i in range(n):
        if src[i] == dst[i]:
            continue
        j = at.get(dst[i])
        if j is None or src[j] == dst[j]:
            continue
        if dst[j] == src[i]:
            return False
        k, steps = j, 0  # walk "the mover on my target" looking for a way back to i
        while steps <= n:
            nxt = at.get(dst[k])
            if nxt is None or src[nxt] == dst[nxt]:
                break
            if nxt == i:
                return False
            k, steps = nxt, steps + 1
    return True


def brute_force_optimum(obstacles: np.ndarray, starts: np.ndarray, goals: np.ndarray) -> int | None:
    """Minimum sum of costs, or None when no plan exists."""
    obstacles = np.asarray(obstacles, dtype=bool)
    s = tuple(tuple(int(c) for c in p) for p in starts)
    g = tuple(tuple(int(c) for c in p) for p in goals)
    dists = [bfs(obstacles, goal) for goal in g]
    n = len(s)

    def h(cells, done):
        return sum(0 if done[i] else dists[i][cells[i]] for i in range(n))

    def options(i, cell, done):
        if done:
            return [(cell, True)]
        opts = [(cell, False)] + [(nb, False) for nb in neighbours(obstacles, cell)]
        if cell == g[i]:
            opts.append((cell, True))
        return opts

    start = (s, (False,) * n)
    best = {start: 0}
    heap = [(h(*start), 0, start)]
    while heap:
        _, cost, (cells, done) = heapq.heappop(heap)
        if cost > best[(cells, done)]:
            continue
        if all(done):
            return cost
        per_agent = [options(i, cells[i], done[i]) for i in range(n)]
        for combo in itertools.product(*per_agent):
            dst = tuple(c for c, _ in combo)
            if not legal_move(cells, dst):
                continue
            nd = tuple(d for _, d in combo)
            ncost = cost + sum(1 for d in nd if not d)
            state = (dst, nd)
            if ncost < best.get(state, 1 << 60):
                best[state] = ncost
                heapq.heappush(heap, (ncost + h(dst, nd), ncost, state))
    return None


def ascii_world(rows: list[str]):
    """Obstacles, starts and goals from a drawing: '#' wall, 'a'..'z' starts, 'A'..'Z' goals."""
    grid = np.array([[ch == "#" for ch in row] for row in rows], dtype=bool)
    starts, goals = {}, {}
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch.islower():
                starts[ch] = (r, c)
            elif ch.isupper():
                goals[ch.lower()] = (r, c)
    names = sorted(starts)
    return grid, np.array([starts[k] for k in names]), np.array([goals[k] for k in names])


@pytest.fixture
def oracle():
    return brute_force_optimum


@pytest.fixture
def drawn():
    return ascii_world


@pytest.fixture
def mirror_legal():
    return legal_move
