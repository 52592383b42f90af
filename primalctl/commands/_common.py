"""What every command shares: the consoles, one-line error reporting, progress bars."""

from __future__ import annotations

import functools
import json
from collections.abc import Callable
from contextlib import contextmanager
from typing import Any, TypeVar

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from primalctl.errors import PrimalError

console = Console()
err_console = Console(stderr=True)
F = TypeVar("F", bound=Callable[..., Any])


def fail(message: str, code: int = 2) -> None:
    """Print one line to stderr and exit non-zero."""
    err_console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


def reports_errors(fn: F) -> F:
    """Turn the library's PrimalError (and file-system errors) into one line on stderr and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except PrimalError as exc:
            fail(str(exc))
        except OSError as exc:
            fail(f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": "))
        except KeyboardInterrupt:
            fail("interrupted", code=130)

    return wrapper  # type: ignore[return-value]


@contextmanager
def progress_bar(description: str, total: int, *, transient: bool = False):
    """A rich progress bar (count, elapsed, remaining) on stderr; yields ``advance(done)``.

    The bar appears with the first update, so a command that fails during its checks prints only its
    error line.
    """
    columns = [TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn()]
    progress = Progress(*columns, console=err_console, transient=transient)
    task = progress.add_task(description, total=total)

    def advance(done: int) -> None:
        if not progress.live.is_started:
            progress.start()
        progress.update(task, completed=done)

    try:
        yield advance
    finally:
        if progress.live.is_started:
            progress.stop()


def print_json(obj: Any) -> None:
    """One JSON object on stdout (for --json flags), nothing else."""
    typer.echo(json.dumps(obj, default=_jsonable))


def _jsonable(value: Any) -> Any:
    import numpy as np

    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
