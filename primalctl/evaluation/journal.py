"""Finished cells of an evaluation, kept on disk so that a killed ``primalctl eval`` resumes where it stopped.

Each finished cell goes to ``OUT/.partial/<key>.npz`` (written to a temporary file, synced, then renamed,
so a kill never leaves half a cell). The key hashes everything that decides the cell's results: the
policy (its kind and options, and the bytes of its checkpoint or of the shipped model), the cell's
description and every world of it (obstacles, starts, goals), the step limit, the prediction steps,
which episodes keep their trajectories, the baseline's settings and primalctl's version. Rerunning the
same command loads the cells whose key matches and runs only the others; change anything and the
affected cells run again; a file that cannot be read is run again too. Once every output of the run is
written its cells are removed, and the folder too unless it holds cells of another evaluation (a killed
36-cell grid rerun as its first 16 cells keeps the other 20 for later). A sampled policy
(``--sample``) draws from one random stream per process, so a resumed sampled run is as valid as an
uninterrupted one but not identical to it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from primalctl.core.npzfile import save_npz_atomic
from primalctl.core.world import World, world_hash
from primalctl.evaluation.metrics import EpisodeMetrics
from primalctl.evaluation.runner import EpisodeRecord

PARTIAL = ".partial"
SCHEMA = 1  # of the files below; part of every key
# an EpisodeRecord's plain fields go into the JSON; its world comes from the rerun, its arrays are stored apart
_SCALARS = tuple(f.name for f in dataclasses.fields(EpisodeRecord) if f.name not in ("world", "step_times", "paths"))


def _feed(h: Any, value: Any) -> None:
    """Hash a value of plain data (dicts, sequences, arrays, numbers, strings, paths) unambiguously."""
    if isinstance(value, dict):
        h.update(b"{")
        for k in sorted(value):
            _feed(h, str(k))
            _feed(h, value[k])
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for v in value:
            _feed(h, v)
        h.update(b"]")
    elif isinstance(value, np.ndarray):
        h.update(f"a{value.dtype.str}{value.shape}".encode())
        h.update(np.ascontiguousarray(value).tobytes())
    else:
        h.update(f"{type(value).__name__}:{value!r};".encode())


def file_digest(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


class Journal:
    """The finished cells of one evaluation under ``out/.partial``; ``run`` is the fingerprint of what is
    shared by every cell (policy, prediction steps, baseline)."""

    def __init__(self, out: Path, run: Any) -> None:
        self.folder = out / PARTIAL
        self._run = run
        self._keys: set[str] = set()  # the cells of this run, for ``clear``
        self._ready: dict[str, tuple] = {}  # cells read by ``ready``, handed out by the next ``load``

    def key(self, cell: dict, worlds: Sequence[World], keeps: Sequence[bool]) -> str:
        h = hashlib.sha256()
        _feed(h, [SCHEMA, self._run, cell, [world_hash(w).hexdigest() for w in worlds], list(keeps)])
        key = h.hexdigest()[:32]
        self._keys.add(key)
        return key

    def _path(self, key: str) -> Path:
        return self.folder / f"{key}.npz"

    def save(self, key: str, records: Sequence[EpisodeRecord], baseline: Sequence[EpisodeMetrics] | None) -> None:
        meta = {"key": key, "records": [{k: getattr(r, k) for k in _SCALARS} for r in records],
                "baseline": None if baseline is None else [dataclasses.asdict(m) for m in baseline]}
        arrays = {"meta": np.array(json.dumps(meta))}
        for i, r in enumerate(records):
            arrays[f"times_{i}"] = r.step_times
            if r.paths is not None:
                arrays[f"paths_{i}"] = r.paths
        self.folder.mkdir(parents=True, exist_ok=True)
        save_npz_atomic(self._path(key), arrays)

    def ready(self, key: str, worlds: Sequence[World]) -> bool:
        """Whether the cell is here and readable; it is kept for the ``load`` that follows (read once)."""
        entry = self.load(key, worlds)
        if entry is not None:
            self._ready[key] = entry
        return entry is not None

    def load(self, key: str, worlds: Sequence[World]
             ) -> tuple[list[EpisodeRecord], list[EpisodeMetrics] | None] | None:
        """The cell's records and baseline metrics, or None when it is not here (or unreadable: run again)."""
        if key in self._ready:
            return self._ready.pop(key)
        path = self._path(key)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z["meta"]))
                if meta["key"] != key or len(meta["records"]) != len(worlds):
                    return None
                records = [EpisodeRecord(world=w, step_times=z[f"times_{i}"],
                                         paths=z[f"paths_{i}"] if f"paths_{i}" in z.files else None, **r)
                           for i, (w, r) in enumerate(zip(worlds, meta["records"], strict=True))]
            baseline = None if meta["baseline"] is None else [EpisodeMetrics(**m) for m in meta["baseline"]]
        except Exception:  # empty, truncated or foreign file (numpy, zipfile, json errors): run the cell again
            return None
        return records, baseline

    def clear(self) -> None:
        """Remove this run's cells; the folder goes too once no other run's cells are left in it."""
        for key in self._keys:
            self._path(key).unlink(missing_ok=True)
        try:
            self.folder.rmdir()
        except OSError:  # missing, or cells of another evaluation (a bigger grid cut down, say) remain
            pass
