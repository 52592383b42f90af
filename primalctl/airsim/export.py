"""export_airsim: validated grid paths to an AirSim folder (settings.json, waypoints, README).

The folder is built next to ``out_dir`` in a temporary directory and renamed into place, so a failed
export never leaves half of it; an existing folder is replaced only if it holds nothing but export files.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from primalctl.airsim.checks import check_paths, flight_warnings
from primalctl.airsim.errors import ExportError
from primalctl.airsim.files import readme, waypoints_csv
from primalctl.airsim.plan import FlightPlan, build_plan, plan_to_dict
from primalctl.airsim.settings import settings_dict
from primalctl.airsim.transform import GridFrame
from primalctl.core.paths import PathReport
from primalctl.core.world import World

EXPORT_FILES = ("settings.json", "waypoints.json", "waypoints.csv", "README.md")


@dataclass(frozen=True)
class ExportResult:
    out_dir: Path
    plan: FlightPlan
    report: PathReport
    warnings: tuple[str, ...]

    @property
    def settings_path(self) -> Path:
        return self.out_dir / "settings.json"

    @property
    def waypoints_path(self) -> Path:
        return self.out_dir / "waypoints.json"


def export_airsim(
    world: World,
    paths: np.ndarray,
    out_dir: str | os.PathLike,
    *,
    frame: GridFrame | None = None,
    velocity: float = 1.0,
    settings_version: float = 1.2,
    source: str = "",
    episode: int | None = None,
) -> ExportResult:
    """Validate ``paths`` (T+1, N, dim) in ``world`` and write the AirSim folder ``out_dir``; ``frame``: where the
    grid lies in AirSim's world (None: ``GridFrame``'s defaults for the world's dimension)."""
    frame = GridFrame(world.dim) if frame is None else frame
    if frame.dim != world.dim:
        raise ExportError(f"the grid frame is for {frame.dim}D, the world is {world.dim}D")
    report = check_paths(world, paths)
    plan = build_plan(paths, frame, velocity=velocity, dims=world.shape, source=str(source), episode=episode)
    warnings = flight_warnings(world, paths)
    texts = {
        "settings.json": _json(settings_dict(plan, settings_version)),
        "waypoints.json": _json(plan_to_dict(plan)),
        "waypoints.csv": waypoints_csv(plan),
        "README.md": readme(plan, float(settings_version), warnings),
    }
    out = Path(out_dir)
    _write_atomically(out, texts)
    return ExportResult(out, plan, report, tuple(warnings))


def _json(doc: dict) -> str:
    return json.dumps(doc, indent=2) + "\n"


def _write_atomically(out: Path, texts: dict[str, str]) -> None:
    _check_replaceable(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        for name, text in texts.items():
            (tmp / name).write_text(text, encoding="utf-8")
        _swap_in(tmp, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _check_replaceable(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise ExportError(f"--out {out} is a file; give a folder path")
    if out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if p.name not in EXPORT_FILES)
        if foreign:
            raise ExportError(
                f"--out {out} holds other files ({', '.join(foreign[:3])}); give an empty or new folder"
            )


def _swap_in(tmp: Path, out: Path) -> None:
    """Rename ``tmp`` to ``out``; an old export folder is moved aside first and removed after."""
    if not out.exists():
        os.replace(tmp, out)
        return
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
    os.rmdir(old)
    os.replace(out, old)
    try:
        os.replace(tmp, out)
    except OSError:
        os.replace(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)
