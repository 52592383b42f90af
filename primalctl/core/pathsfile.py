"""The paths file: trajectories of whole episodes (what ``eval --save-paths`` writes, ``export-airsim`` reads).

Schema (HDF5, docs/dataset.md "Paths files"): file attrs ``schema = "primalctl.paths"``,
``schema_version = 1``; one group per episode ``/episodes/NNNNNNN`` holding the world (``obstacles``
uint8, ``starts``/``goals`` int32 (N, D)) and ``paths`` (int16/int32 (T+1, N, D), t = 0 the starts),
with attributes such as ``success``, ``steps``, ``policy`` and ``source``. Written atomically.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from primalctl import __version__
from primalctl.core.dataset import COMPRESS, decode_attrs, encode_attrs, key
from primalctl.core.world import World
from primalctl.errors import DatasetError

SCHEMA = "primalctl.paths"
SCHEMA_VERSION = 1


@dataclass(frozen=True)
class Episode:
    index: int
    world: World
    paths: np.ndarray
    attrs: dict[str, Any]


def write_episodes(path: str | Path, episodes: list[tuple[World, np.ndarray, dict[str, Any]]]) -> Path:
    """Write (world, paths, attrs) episodes to a new paths file (replacing any old one, atomically)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with h5py.File(tmp, "w") as f:
            f.attrs["schema"] = SCHEMA
            f.attrs["schema_version"] = SCHEMA_VERSION
            f.attrs["written_by"] = f"primalctl {__version__}"
            group = f.create_group("episodes")
            for i, (world, paths, attrs) in enumerate(episodes):
                g = group.create_group(key(i))
                g.create_dataset("obstacles", data=world.obstacles.astype(np.uint8), chunks=True, **COMPRESS)
                g.create_dataset("starts", data=world.starts.astype(np.int32))
                g.create_dataset("goals", data=world.goals.astype(np.int32))
                dtype = np.int16 if max(world.shape) < 2**15 else np.int32
                g.create_dataset("paths", data=np.asarray(paths).astype(dtype), chunks=True, **COMPRESS)
                encode_attrs(g.attrs, {"name": world.name, **attrs})
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _open(path: Path) -> h5py.File:
    if not path.is_file():
        raise DatasetError(f"paths file {path} does not exist; write one with `primalctl eval --save-paths FILE`")
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise DatasetError(f"{path} cannot be opened as HDF5 ({str(exc).splitlines()[0]})") from exc
    if f.attrs.get("schema") != SCHEMA:
        f.close()
        raise DatasetError(f"{path} is not a primalctl paths file (schema attribute '{SCHEMA}' missing)")
    return f


def is_paths_file(path: str | Path) -> bool:
    try:
        with h5py.File(path, "r") as f:
            return f.attrs.get("schema") == SCHEMA
    except OSError:
        return False


def count_episodes(path: str | Path) -> int:
    with _open(Path(path)) as f:
        return len(f["episodes"])


def read_episode(path: str | Path, index: int) -> Episode:
    path = Path(path)
    with _open(path) as f:
        n = len(f["episodes"])
        if not 0 <= index < n:
            raise DatasetError(f"episode {index} is not in {path}, which holds {n} episodes (0..{n - 1})")
        g = f["episodes"][key(index)]
        attrs = decode_attrs(g.attrs)
        world = World(g["obstacles"][()].astype(bool), g["starts"][()], g["goals"][()], name=str(attrs.get("name", "")))
        return Episode(index, world, g["paths"][()].astype(np.int64), attrs)
