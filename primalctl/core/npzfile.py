"""Small ``.npz`` files that a kill never leaves half-written: the entries of the expert's and eval's journals."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def save_npz_atomic(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` to ``path`` through ``.<stem>.<pid>.tmp.npz`` beside it: saved, synced, then renamed
    onto ``path``; the temporary file is removed if anything fails."""
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.npz")
    try:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
