"""The ``primalctl`` command line: every subcommand is registered here, explicitly."""

from __future__ import annotations

import typer

from primalctl import __version__
from primalctl.commands.bench import bench_app
from primalctl.commands.dataset import dataset_app
from primalctl.commands.demo import demo
from primalctl.commands.eval import eval_cmd
from primalctl.commands.export_airsim import export_airsim
from primalctl.commands.gen_maps import gen_maps
from primalctl.commands.solve_expert import solve_expert
from primalctl.commands.train import train

app = typer.Typer(
    name="primalctl",
    help="PRIMAL, 3D PRIMAL and PRIMALc for multi-agent pathfinding: worlds, expert, training, evaluation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"primalctl {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit.")) -> None:
    """PRIMAL, 3D PRIMAL and PRIMALc for multi-agent pathfinding."""


app.command("gen-maps")(gen_maps)
app.command("solve-expert")(solve_expert)
app.command("eval")(eval_cmd)
app.add_typer(dataset_app, name="dataset")
app.command("train")(train)
app.command("export-airsim")(export_airsim)
app.command("demo")(demo)
app.add_typer(bench_app, name="bench")


def main() -> None:
    app()
