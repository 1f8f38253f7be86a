"""The ``fieldscout`` command (typer). Subcommands live in their own modules; this one only
assembles them: ``demo``, ``run``, ``sweep``, ``fields``, ``gains``, ``check``, ``figures``, ``bench``."""

from __future__ import annotations

import typer

from . import check as _check
from . import demo as _demo
from . import fields as _fields
from . import figures as _figures
from . import gains as _gains
from . import run as _run
from . import sweep as _sweep
from .bench import bench_app

__all__ = ["app", "main"]

CHECK_EXAMPLES = """Examples:

  fieldscout check examples/peak_then_contours.mdl

  fieldscout check mission.mdl --json | jq '.diagnostics[].message'

The language is described in docs/language.md."""

app = typer.Typer(
    name="fieldscout",
    help="Reactive reconnaissance of unknown scalar fields (Baronov & Baillieul, 2011).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _print_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"fieldscout {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True, help="print the version and exit"
    ),
) -> None:
    """fieldscout: missions for a unicycle robot with one point sensor."""


app.command("demo", epilog=_demo.EPILOG)(_demo.demo)
app.command("run", epilog=_run.EPILOG)(_run.run)
app.command("sweep", epilog=_sweep.EPILOG)(_sweep.sweep)
app.command("gains", epilog=_gains.EPILOG)(_gains.gains)
app.command("check", epilog=CHECK_EXAMPLES)(_check.check)
app.add_typer(_fields.app, name="fields")
app.command("figures")(_figures.figures)
app.add_typer(bench_app, name="bench")


def main() -> None:
    """Console-script entry point (also ``python -m fieldscout``)."""
    app(prog_name="fieldscout")
