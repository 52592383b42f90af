"""A crash-proof journal of expert results, folded into an HDF5 dataset from time to time.

Each finished world is written at once as its own small file (``NNNNNNN.npz`` in ``<target>.journal/``,
through a temporary name and an atomic rename), so a SIGKILL loses at most the searches in flight.
``fold`` copies the entries into the target dataset (itself written atomically) and only then
deletes them, so an entry is always in the journal, in the dataset, or in both, never lost.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from primalctl.core.dataset import DatasetWriter, key
from primalctl.core.npzfile import save_npz_atomic


class Journal:
    def __init__(self, target: Path) -> None:
        self.target = Path(target)
        self.dir = self.target.with_name(self.target.name + ".journal")

    def write(self, index: int, paths: np.ndarray | None, attrs: dict[str, Any]) -> None:
        self.dir.mkdir(exist_ok=True)
        arrays = {"meta": np.array(json.dumps(attrs))}
        if paths is not None:
            arrays["paths"] = paths
        save_npz_atomic(self.dir / f"{key(index)}.npz", arrays)

    def entries(self) -> list[int]:
        if not self.dir.is_dir():
            return []
        return sorted(int(p.stem) for p in self.dir.glob("[0-9]*.npz"))

    def read(self, index: int) -> tuple[np.ndarray | None, dict[str, Any]]:
        with np.load(self.dir / f"{key(index)}.npz") as data:
            paths = data["paths"] if "paths" in data else None
            return paths, json.loads(str(data["meta"]))

    def fold(self, file_attrs: dict[str, Any] | None = None, template: Path | None = None) -> int:
        """Move every entry into the target dataset; returns how many were folded."""
        indices = self.entries()
        if not indices and self.target.exists():
            return 0
        use_template = template if (template is not None and not self.target.exists()) else None
        with DatasetWriter(self.target, template=use_template) as writer:
            if file_attrs:
                writer.set_attrs(file_attrs)
            for i in indices:
                paths, attrs = self.read(i)
                writer.put_solution(i, paths, attrs)
        for i in indices:
            (self.dir / f"{key(i)}.npz").unlink(missing_ok=True)
        for stale in self.dir.glob(".*.tmp.npz") if self.dir.is_dir() else []:
            stale.unlink(missing_ok=True)
        if self.dir.is_dir() and not any(self.dir.iterdir()):
            self.dir.rmdir()
        return len(indices)
