"""``primalctl export-airsim``: planned grid paths to AirSim settings, waypoints and (optionally) a flight."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from primalctl.commands._common import console, err_console, fail, reports_errors


def _load(source: Path, world_index: int | None, episode: int | None):
    """(world, paths, label) from a solved dataset (--world) or a paths file (--episode)."""
    from primalctl.core.dataset import Dataset
    from primalctl.core.pathsfile import is_paths_file, read_episode

    if not source.is_file():
        fail(f"{source} does not exist; give a dataset solved by solve-expert or a paths file from eval --save-paths")
    if is_paths_file(source):
        if world_index is not None:
            fail(f"{source} is a paths file: choose an episode with --episode, not --world")
        ep = read_episode(source, episode or 0)
        return ep.world, ep.paths, ep.index
    if episode is not None:
        fail(f"{source} is a dataset: choose a world with --world, not --episode")
    index = world_index or 0
    with Dataset(source) as ds:
        world = ds.world(index)
        sol = ds.solution(index)
    if sol is None or sol.paths is None:
        why = "no expert solution" if sol is None else f"no solved paths (status {sol.status})"
        fail(f"world {index} of {source} has {why}; run `primalctl solve-expert {source}` first")
    return world, sol.paths, index


def _origin(text: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3:
        fail(f"--origin {text!r} must be three numbers N,E,D in metres, e.g. 0,0,0")
    return values  # type: ignore[return-value]


@reports_errors
def export_airsim(
    source: Annotated[Path, typer.Argument(help="Dataset solved by solve-expert, or a paths file from eval.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder for settings.json and waypoints.")] = Path(
        "airsim"),
    world: Annotated[int | None, typer.Option("--world", help="World index in a dataset (default 0).")] = None,
    episode: Annotated[int | None, typer.Option(help="Episode index in a paths file (default 0).")] = None,
    cell_size: Annotated[float, typer.Option(help="Edge of one grid cell in metres.")] = 2.0,
    origin: Annotated[str, typer.Option(help="NED metres N,E,D of the grid's floor corner in AirSim.")] = "0,0,0",
    velocity: Annotated[float, typer.Option(help="Drone speed in m/s (step time = cell size / velocity).")] = 1.0,
    altitude: Annotated[float, typer.Option(help="Flight altitude in metres for 2D paths.")] = 2.0,
    settings_version: Annotated[float, typer.Option(
        help="settings.json SettingsVersion: 1.2 (AirSim) or 2.0 (Cosys-AirSim).")] = 1.2,
    fly_: Annotated[bool, typer.Option("--fly", help="Fly the plan in a running simulator (extra: airsim).")] = False,
    dry_run: Annotated[bool, typer.Option(help="Print the flight plan step by step without connecting.")] = False,
    host: Annotated[str, typer.Option(help="Simulator RPC host.")] = "127.0.0.1",
    port: Annotated[int, typer.Option(help="Simulator RPC port.")] = 41451,
    step_timeout: Annotated[float | None, typer.Option(help="Seconds a lock-step may take before failing.")] = None,
) -> None:
    """Write AirSim settings.json, waypoints.json/.csv and a README for one solved world or episode.

    Paths are validated first (a collision or illegal move is refused). Positions are AirSim world NED
    metres and each drone's local frame (local = world - spawn); see docs/coordinates.md.
    """
    from primalctl.airsim.dryrun import describe_plan
    from primalctl.airsim.export import export_airsim as export
    from primalctl.airsim.transform import GridFrame

    if cell_size <= 0 or velocity <= 0:
        fail("--cell-size and --velocity must be positive")
    if settings_version not in (1.2, 2.0):
        fail(f"--settings-version {settings_version} is not supported: use 1.2 (AirSim) or 2.0 (Cosys-AirSim)")
    grid_world, paths, index = _load(source, world, episode)
    frame = GridFrame(grid_world.dim, cell_size, _origin(origin), altitude)
    result = export(grid_world, paths, out, frame=frame, velocity=velocity, settings_version=settings_version,
                    source=str(source), episode=index)
    plan = result.plan
    console.print(f"exported {len(plan.drones)} drones, {plan.num_steps} steps "
                  f"({plan.num_steps * plan.step_duration:.0f} s of flight) to {result.out_dir}/")
    for warning in result.warnings:
        err_console.print(f"[yellow]warning:[/] {warning}")
    if dry_run:
        for line in describe_plan(plan):
            console.print(line, highlight=False)
    if fly_:
        from primalctl.airsim.fly import fly
        from primalctl.airsim.progress import live_progress

        with live_progress(plan, console=err_console) as progress:
            flight = fly(plan, host, port, step_timeout=step_timeout, progress=progress)
        console.print(f"flight finished: {flight.steps} steps, {flight.moves} moves, {flight.seconds:.1f} s; "
                      "drones landed")
