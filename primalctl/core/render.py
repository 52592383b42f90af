"""Pictures of a world: ASCII text and RGB arrays (3D worlds are shown as a top view, max over z)."""

from __future__ import annotations

import numpy as np


def palette(n: int) -> np.ndarray:
    """n distinct, deterministic colours (golden-angle hues)."""
    hues = (np.arange(n) * 0.61803398875) % 1.0
    h6 = hues * 6.0
    x = 1 - np.abs(h6 % 2 - 1)
    rgb = np.zeros((n, 3))
    for lo, (r, g, b) in enumerate([(1, 0, 0), (0, 1, 0), (0, 0, 1), (0, 0, 1), (0, 1, 0), (1, 0, 0)]):
        sel = (h6 >= lo) & (h6 < lo + 1)
        rgb[sel] = np.stack([np.where(r, 1.0, x), np.where(g, 1.0, x), np.where(b, 1.0, x)], axis=1)[sel]
    rgb = np.where(rgb == 1.0, 0.9, rgb * 0.8)
    return (rgb * 255).astype(np.uint8)


def _top(obstacles: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if obstacles.ndim == 3:
        return obstacles.any(axis=2), cells[:, :2]
    return obstacles, cells


def render_ansi(obstacles: np.ndarray, positions: np.ndarray, goals: np.ndarray) -> str:
    """'#' obstacle, '.' free, 'A'.. agents, 'a'.. their goals ('*' agent on its goal); 3D: top view."""
    grid, pos = _top(obstacles, positions)
    _, gl = _top(obstacles, goals)
    chars = np.where(grid, "#", ".").astype("<U1")
    letters = [chr(ord("A") + i % 26) for i in range(len(pos))]
    for i, g in enumerate(gl):
        chars[tuple(g)] = letters[i].lower()
    for i, p in enumerate(pos):
        chars[tuple(p)] = "*" if np.array_equal(p, gl[i]) else letters[i]
    return "\n".join("".join(row) for row in chars) + "\n"


def render_rgb(obstacles: np.ndarray, positions: np.ndarray, goals: np.ndarray, scale: int = 8) -> np.ndarray:
    """An RGB image (H*scale, W*scale, 3): obstacles dark, agents filled squares, goals small squares."""
    grid, pos = _top(obstacles, positions)
    _, gl = _top(obstacles, goals)
    img = np.where(grid[..., None], np.uint8(60), np.uint8(235)).astype(np.uint8)
    img = np.repeat(np.repeat(img, scale, axis=0), scale, axis=1)
    img = np.repeat(img, 3, axis=2) if img.shape[2] == 1 else img
    colours = palette(len(pos))
    q = max(1, scale // 4)
    for i, g in enumerate(gl):
        r, c = g[0] * scale, g[1] * scale
        img[r + q : r + scale - q, c + q : c + scale - q] = colours[i]
    for i, p in enumerate(pos):
        r, c = p[0] * scale, p[1] * scale
        img[r + 1 : r + scale - 1, c + 1 : c + scale - 1] = colours[i]
    return img
