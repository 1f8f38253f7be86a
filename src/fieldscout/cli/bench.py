"""``fieldscout bench``: the performance workloads (docs/design.md), measured after compilation."""

from __future__ import annotations

import json as _json
from pathlib import Path
from typing import Annotated

import typer

from ._common import friendly

bench_app = typer.Typer(
    help="Run a performance workload and print its rate (see benchmarks/ for comparisons with the C references).",
    no_args_is_help=True,
)


@bench_app.command("w1")
def w1(
    agents: Annotated[int, typer.Option("--agents", "-n", min=1, help="Number of robots.")] = 10_000,
    steps: Annotated[int, typer.Option("--steps", "-s", min=1, help="Control periods per robot (dt = 0.02 s).")] = 1000,
    threads: Annotated[int, typer.Option("--threads", "-t", min=1, help="Worker threads.")] = 1,
    final_states: Annotated[
        Path | None,
        typer.Option("--final-states", help="Write each robot's final 'x y theta' to this file, one robot a line."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object instead of text.")] = False,
) -> None:
    """Workload W1: N robots following the isoline 0.5 of `hills` (the exact definition is benchmarks/w1_ref.c).

    Prints `agent_steps_per_s <number>`, measured after compilation (compile or cache-load time is
    reported separately).

    Example: fieldscout bench w1 --agents 10000 --steps 1000 --threads 2
    """
    from ..bench import run_w1

    if final_states is not None and not final_states.parent.exists():
        typer.echo(f"error: the folder of --final-states ({final_states.parent}) does not exist", err=True)
        raise typer.Exit(2)
    info = run_w1(agents, steps, threads, final_states=final_states)
    if as_json:
        typer.echo(_json.dumps(info))
        return
    typer.echo(f"agent_steps_per_s {info['agent_steps_per_s']:.6g}")
    typer.echo(f"seconds {info['seconds']:.6g}")
    typer.echo(f"compile_or_cache_load_seconds {info['compile_or_cache_load_seconds']:.3g}")
    typer.echo(f"checksum {info['checksum']:.12g}")


@bench_app.command("recon")
@friendly("bench recon")
def recon(
    fields: Annotated[list[str] | None, typer.Option("--field", "--fields", "-f", help="A benchmark field (repeat "
                                                     "for more); default: all of them.")] = None,  # fmt: skip
    tasks: Annotated[list[str] | None, typer.Option("--task", help="maxima, ascent, isoline or reconstruction "
                                                    "(repeat for more); default: all.")] = None,  # fmt: skip
    variants: Annotated[list[str] | None, typer.Option("--variant", help="conservative and/or aggressive.")] = None,
    eps: Annotated[list[float] | None, typer.Option("--eps", help="Localisation tolerance(s) of the maxima task "
                                                    "(default: each field's own).")] = None,  # fmt: skip
    seed: Annotated[int, typer.Option("--seed", help="Seed of every sensor and strategy.")] = 0,
    suite: Annotated[str | None, typer.Option("--suite", help="Run the suite benchmark instead: catalogue, random "
                                              "or random-tune (one row per field and method).")] = None,  # fmt: skip
    limit: Annotated[int | None, typer.Option("--limit", min=1, help="With --suite: at most N fields, spread over "
                                              "the suite.")] = None,  # fmt: skip
    methods: Annotated[list[str] | None, typer.Option("--method", help="With --suite: the methods (repeat); "
                                                      "default: all.")] = None,  # fmt: skip
    start_seed: Annotated[int, typer.Option("--start-seed", help="With --suite: seed of each field's start.")] = 0,
    workers: Annotated[int, typer.Option("--workers", min=1, help="With --suite: worker processes.")] = 2,
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Also write OUT.csv and OUT.md.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the rows as a JSON list instead of a table.")] = False,
) -> None:
    """Reconnaissance: the path and time each method (reconnoitre, raster, chemotaxis, extremum
    seeking, sliding mode, the isoline law) needs to localise the maxima, climb, map an isoline
    and reconstruct the field, as ratios to the raster scan and to the optimum.

    The full table takes tens of minutes; one field and task takes seconds to a minute.

    With --suite: every method (reconnoitre's two variants, the lawnmower with an RBF
    reconstruction at its best spacing, the samples-only lawnmower, the GP adaptive sampler, the
    oracle tour) on every field of the suite: recall, false claims, path until the last
    significant maximum was claimed, ratios to the lawnmower and to the GP sampler, and how each
    run stopped; then summary lines. The whole random suite takes hours; --limit 4 minutes.

    Example: fieldscout bench recon --field radial-gaussian --task ascent --task isoline

    Example: fieldscout bench recon --suite random --limit 4 --out benchmarks/results/recon_random
    """
    if suite is not None:
        _suite(suite, fields, limit, methods, start_seed, seed, workers, out, quiet, as_json)
        return
    import sys

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..bench import SETUPS
    from ..bench.report import TASKS, recon_report, to_markdown
    from ..errors import did_you_mean
    from ._common import fail

    fields = fields or list(SETUPS)
    tasks = tasks or list(TASKS)
    variants = variants or ["conservative", "aggressive"]
    for given, known, what in ((fields, SETUPS, "field"), (tasks, TASKS, "task"),
                               (variants, ("conservative", "aggressive"), "variant")):  # fmt: skip
        for g in given:
            if g not in known:
                fail(f"no {what} {g!r}{did_you_mean(g, known)}; the {what}s are "
                     f"{', '.join(known)}.", 2)  # fmt: skip
    if out is not None and not out.parent.exists():
        fail(f"the folder of --out ({out.parent}) does not exist.", 2)
    eps_list = list(eps) if eps else [None]
    total = len(fields) * (len(tasks) + ("maxima" in tasks) * (len(eps_list) - 1))
    bar = None
    if not (quiet or as_json):
        bar = Progress(TextColumn("{task.description:<32}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                       console=Console(file=sys.stderr), transient=True)  # fmt: skip
    state = {"task": None, "started": 0}

    def progress(message: str) -> None:
        if bar is None:
            return
        if state["started"]:
            bar.advance(state["task"])
        state["started"] += 1
        bar.update(state["task"], description=message)

    try:
        if bar is not None:
            with bar:
                state["task"] = bar.add_task("starting", total=total)
                df = recon_report(fields, tasks=tasks, variants=variants, eps=eps_list, seed=seed, progress=progress)
        else:
            df = recon_report(fields, tasks=tasks, variants=variants, eps=eps_list, seed=seed)
    except KeyboardInterrupt:
        fail("interrupted; nothing was written.", 130)
    if out is not None:
        df.to_csv(out.with_suffix(".csv"), index=False)
        out.with_suffix(".md").write_text(to_markdown(df) + "\n", encoding="utf-8")
    if as_json:
        typer.echo(df.to_json(orient="records"))
        return
    typer.echo(to_markdown(df))


def _suite(suite, fields, limit, methods, start_seed, seed, workers, out, quiet, as_json) -> None:
    """``bench recon --suite``: `fieldscout.bench.recon_suite` with a progress bar."""
    import sys

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..bench.suite import METHODS, recon_suite
    from ..bench.suite_report import suite_markdown, write_suite
    from ..errors import did_you_mean
    from ._common import fail

    for m in methods or ():
        if m not in METHODS:
            fail(f"no method {m!r}{did_you_mean(m, METHODS)}; the methods are {', '.join(METHODS)}.", 2)
    if out is not None and not out.parent.exists():
        fail(f"the folder of --out ({out.parent}) does not exist.", 2)
    kw = dict(fields=fields, limit=limit, methods=tuple(methods or METHODS), start_seed=start_seed, seed=seed,
              workers=workers, keep=out is not None)  # fmt: skip
    bar = None
    if not (quiet or as_json):
        bar = Progress(TextColumn("{task.description:<40}"), BarColumn(), MofNCompleteColumn(),
                       TimeElapsedColumn(), console=Console(file=sys.stderr), transient=True)  # fmt: skip
        task = bar.add_task(f"suite {suite}", total=None)

    def progress(done, total, row, partial=None):
        if bar is not None:
            bar.update(task, total=total, completed=done, description=f"{row['field']}: {row['method']}")
        if out is not None and partial is not None:  # a run killed later keeps the rows it measured
            write_suite(partial, out)

    try:
        if bar is not None:
            with bar:
                df = recon_suite(suite, progress=progress, **kw)
        else:
            df = recon_suite(suite, progress=progress, **kw)
    except KeyboardInterrupt:
        fail("interrupted; the rows measured so far are in --out (if given).", 130)
    if out is not None:
        write_suite(df, out)
    if as_json:
        typer.echo(df.to_json(orient="records"))
        return
    typer.echo(suite_markdown(df))
