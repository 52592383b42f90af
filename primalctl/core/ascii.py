"""Small worlds drawn as text, for tests, examples and bug reports.

``#`` obstacle, ``.`` free, ``A``..``Z`` agent 0..25 start, ``a``..``z`` its goal.
Rows are array axis 0, columns axis 1. 3D worlds are several 2D layers (axis 2 = layer index) separated
by a blank line. Agents without a drawn goal keep their start as goal.
"""

from __future__ import annotations

import numpy as np

from primalctl.core.world import World
from primalctl.errors import MapFormatError


def _layers(text: str) -> list[list[str]]:
    layers, current = [], []
    for line in text.strip("\n").splitlines():
        line = line.strip()
        if not line:
            if current:
                layers.append(current)
                current = []
            continue
        current.append(line)
    if current:
        layers.append(current)
    return layers


def world_from_ascii(text: str, name: str = "ascii") -> World:
    """Parse a drawing into a World (2D for one block of rows, 3D for several)."""
    layers = _layers(text)
    if not layers:
        raise MapFormatError("empty drawing")
    rows, cols = len(layers[0]), len(layers[0][0])
    if any(len(layer) != rows or any(len(r) != cols for r in layer) for layer in layers):
        raise MapFormatError("every row and every layer of the drawing must have the same size")
    dim = 2 if len(layers) == 1 else 3
    shape = (rows, cols) if dim == 2 else (rows, cols, len(layers))
    obstacles = np.zeros(shape, dtype=bool)
    starts: dict[int, tuple[int, ...]] = {}
    goals: dict[int, tuple[int, ...]] = {}
    for k, layer in enumerate(layers):
        for i, row in enumerate(layer):
            for j, ch in enumerate(row):
                cell = (i, j) if dim == 2 else (i, j, k)
                if ch == "#":
                    obstacles[cell] = True
                elif ch.isupper():
                    starts[ord(ch) - ord("A")] = cell
                elif ch.islower():
                    goals[ord(ch) - ord("a")] = cell
                elif ch != ".":
                    raise MapFormatError(f"unknown character {ch!r} in drawing at row {i}, column {j}")
    n = len(starts)
    if sorted(starts) != list(range(n)):
        raise MapFormatError("agents must be lettered A, B, C, ... without gaps")
    if any(g >= n for g in goals):
        raise MapFormatError("a goal letter has no agent")
    s = np.array([starts[i] for i in range(n)], dtype=np.int64).reshape(n, dim)
    g = np.array([goals.get(i, starts[i]) for i in range(n)], dtype=np.int64).reshape(n, dim)
    return World(obstacles, s, g, name=name)
