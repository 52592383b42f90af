"""The HDF5 dataset shared by gen-maps, solve-expert and train (schema: docs/dataset.md).

Writers never modify a dataset in place: ``DatasetWriter`` works on a temporary copy beside the file and
atomically renames it over the original when the block exits without error, so a reader (or a process
killed at any moment) always sees a complete, consistent file.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from primalctl import __version__
from primalctl.core.world import World
from primalctl.errors import DatasetError

SCHEMA = "primalctl.dataset"
SCHEMA_VERSION = 1
WORLDS = "worlds"
RUNS = "runs"
SOLUTIONS = "solutions"
COMPRESS = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


def key(index: int) -> str:
    """Group name of world ``index`` (zero-padded so that names sort like indices)."""
    return f"{index:07d}"


@dataclass(frozen=True)
class WorldRecord:
    index: int
    world: World
    attrs: dict[str, Any]


@dataclass(frozen=True)
class SolutionRecord:
    """An expert result for world ``index``: ``paths`` (T+1, N, D) when status is "solved", else None."""

    index: int
    status: str
    paths: np.ndarray | None
    attrs: dict[str, Any]


def _check_schema(f: h5py.File, path: Path) -> None:
    schema = f.attrs.get("schema")
    if schema != SCHEMA:
        raise DatasetError(f"{path} is not a primalctl dataset (no '{SCHEMA}' schema attribute); "
                           "make one with `primalctl gen-maps --out FILE.h5`")
    version = int(f.attrs.get("schema_version", -1))
    if version > SCHEMA_VERSION:
        raise DatasetError(f"{path} uses dataset schema {version}, newer than this primalctl's "
                           f"{SCHEMA_VERSION}; upgrade primalctl")


def _open_h5(path: Path, mode: str) -> h5py.File:
    try:
        return h5py.File(path, mode)
    except OSError as exc:
        raise DatasetError(f"{path} cannot be opened as HDF5 ({str(exc).splitlines()[0]}); "
                           "give a dataset written by primalctl gen-maps") from exc


class Dataset:
    """Read access to a dataset; use as a context manager."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise DatasetError(f"dataset {self.path} does not exist; create it with `primalctl gen-maps`")
        self._f = _open_h5(self.path, "r")
        try:
            _check_schema(self._f, self.path)
        except DatasetError:
            self._f.close()
            raise

    def __enter__(self) -> Dataset:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._f.close()

    @property
    def attrs(self) -> dict[str, Any]:
        return dict(self._f.attrs)

    def __len__(self) -> int:
        return len(self._f[WORLDS]) if WORLDS in self._f else 0

    def record(self, index: int) -> WorldRecord:
        if not 0 <= index < len(self):
            raise DatasetError(
                f"world {index} is not in {self.path}, which holds {len(self)} worlds (0..{len(self) - 1})")
        g = self._f[WORLDS][key(index)]
        name = str(g.attrs.get("name", ""))
        world = World(g["obstacles"][()].astype(bool), g["starts"][()], g["goals"][()], name=name)
        return WorldRecord(index, world, decode_attrs(g.attrs))

    def world(self, index: int) -> World:
        return self.record(index).world

    def __iter__(self) -> Iterator[WorldRecord]:
        for i in range(len(self)):
            yield self.record(i)

    def solution(self, index: int) -> SolutionRecord | None:
        """The stored expert result of world ``index``, or None if it has none yet."""
        return read_solution(self._f, index)

    def solution_status(self, index: int) -> str | None:
        """The status of world ``index``'s stored result (without reading its paths), or None."""
        if SOLUTIONS not in self._f or key(index) not in self._f[SOLUTIONS]:
            return None
        status = self._f[SOLUTIONS][key(index)].attrs.get("status", "")
        return status.decode() if isinstance(status, bytes) else str(status)

    def solution_indices(self) -> set[int]:
        return {int(k) for k in self._f[SOLUTIONS]} if SOLUTIONS in self._f else set()

    def runs(self) -> list[dict[str, Any]]:
        if RUNS not in self._f:
            return []
        return [decode_attrs(self._f[RUNS][k].attrs) for k in sorted(self._f[RUNS])]

    def group(self, name: str) -> h5py.Group | None:
        """A top-level group (e.g. solutions) for the modules that own it; None if absent."""
        return self._f[name] if name in self._f else None


def decode_attrs(attrs: h5py.AttributeManager) -> dict[str, Any]:
    """HDF5 attributes as Python values (``encode_attrs``' ``*_json`` ones parsed back); the paths file's too."""
    out: dict[str, Any] = {}
    for k, v in attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        if isinstance(v, str) and k.endswith("_json"):
            out[k[: -len("_json")]] = json.loads(v)
        elif isinstance(v, np.generic):
            out[k] = v.item()
        elif isinstance(v, np.ndarray):
            out[k] = v.tolist()
        else:
            out[k] = v
    return out


def encode_attrs(target: h5py.AttributeManager, attrs: dict[str, Any]) -> None:
    """``attrs`` as HDF5 attributes: scalars as they are, containers and None as JSON under ``<key>_json``."""
    for k, v in attrs.items():
        if isinstance(v, (dict, list, tuple)) or v is None:
            target[k + "_json"] = json.dumps(v, sort_keys=True)
        else:
            target[k] = v


def read_solution(f: h5py.File, index: int) -> SolutionRecord | None:
    if SOLUTIONS not in f or key(index) not in f[SOLUTIONS]:
        return None
    g = f[SOLUTIONS][key(index)]
    attrs = decode_attrs(g.attrs)
    paths = g["paths"][()].astype(np.int64) if "paths" in g else None
    return SolutionRecord(index, str(attrs.get("status", "")), paths, attrs)


class DatasetWriter:
    """Appends to a dataset through a temporary copy, renamed over the original on success.

    ``template``: start from a copy of another dataset instead (the target must not exist yet).
    """

    def __init__(self, path: str | Path, template: str | Path | None = None) -> None:
        self.path = Path(path)
        self.template = Path(template) if template is not None else None
        self.tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self._f: h5py.File | None = None

    def __enter__(self) -> DatasetWriter:
        source = self.template or (self.path if self.path.exists() else None)
        if source is not None:
            with _open_h5(source, "r") as f:
                _check_schema(f, source)
            shutil.copyfile(source, self.tmp)
            self._f = _open_h5(self.tmp, "a")
        else:
            if not self.path.parent.exists():
                raise DatasetError(f"folder {self.path.parent} does not exist; create it first")
            self._f = _open_h5(self.tmp, "w")
            self._f.attrs["schema"] = SCHEMA
            self._f.attrs["schema_version"] = SCHEMA_VERSION
        self._f.attrs["written_by"] = f"primalctl {__version__}"
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        assert self._f is not None
        self._f.flush()
        self._f.close()
        if exc_type is None:
            with open(self.tmp, "rb") as fh:
                os.fsync(fh.fileno())
            os.replace(self.tmp, self.path)
        else:
            self.tmp.unlink(missing_ok=True)

    @property
    def file(self) -> h5py.File:
        assert self._f is not None, "use DatasetWriter as a context manager"
        return self._f

    def __len__(self) -> int:
        return len(self.file[WORLDS]) if WORLDS in self.file else 0

    def add_run(self, attrs: dict[str, Any]) -> int:
        runs = self.file.require_group(RUNS)
        index = len(runs)
        encode_attrs(runs.create_group(key(index)).attrs, attrs)
        return index

    def set_attrs(self, attrs: dict[str, Any]) -> None:
        encode_attrs(self.file.attrs, attrs)

    def put_solution(self, index: int, paths: np.ndarray | None, attrs: dict[str, Any]) -> None:
        """Store (or replace) the expert result of world ``index``."""
        sols = self.file.require_group(SOLUTIONS)
        name = key(index)
        if name in sols:
            del sols[name]
        g = sols.create_group(name)
        if paths is not None:
            dtype = np.int16 if paths.size == 0 or int(np.abs(paths).max()) < 2**15 else np.int32
            g.create_dataset("paths", data=paths.astype(dtype), chunks=True, **COMPRESS)
        encode_attrs(g.attrs, attrs)

    def add_world(self, world: World, attrs: dict[str, Any]) -> int:
        worlds = self.file.require_group(WORLDS)
        index = len(worlds)
        g = worlds.create_group(key(index))
        g.create_dataset("obstacles", data=world.obstacles.astype(np.uint8), chunks=True, **COMPRESS)
        for name in ("starts", "goals"):
            g.create_dataset(name, data=getattr(world, name).astype(np.int32), chunks=True, **COMPRESS)
        base = {"dim": world.dim, "shape": list(world.shape), "num_agents": world.num_agents,
                "density": world.density, "name": world.name}
        encode_attrs(g.attrs, {**base, **attrs})
        return index


@contextmanager
def open_dataset(path: str | Path) -> Iterator[Dataset]:
    ds = Dataset(path)
    try:
        yield ds
    finally:
        ds.close()
