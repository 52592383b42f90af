"""A rich live view of a flight: a bar over the timesteps and what the drones are doing."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from primalctl.airsim.fly import FlightEvent
from primalctl.airsim.plan import FlightPlan


def _status(event: FlightEvent) -> str:
    if event.phase == "step":
        moving = ", ".join(event.moving) if event.moving else "all holding"
        return f"step {event.step}: {moving}"
    return {"takeoff": "taking off", "land": "landing", "done": "landed"}.get(event.phase, event.phase)


@contextmanager
def live_progress(
    plan: FlightPlan, console: Console | None = None
) -> Iterator[Callable[[FlightEvent], None]]:
    """Yield a ``progress`` callback for ``fly`` that drives a live bar while the block runs."""
    columns = (
        TextColumn("[bold]flying"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("{task.fields[status]}"),
    )
    with Progress(*columns, console=console) as bar:
        task = bar.add_task("flight", total=plan.num_steps, status="connecting")

        def on_event(event: FlightEvent) -> None:
            done = event.step + 1 if event.phase in ("step", "done") else None
            bar.update(task, completed=done, status=_status(event))

        yield on_event
