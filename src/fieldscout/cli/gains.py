"""``fieldscout gains``: the theory module's recommended gains for a catalogue field, the bounds
they rest on (M̄, κ̄f, κ̄g) and what the theorems then promise."""

from __future__ import annotations

import math

import typer
from rich.padding import Padding
from rich.table import Table

from .. import fields as F
from .. import theory as th
from ._common import JSON, QUIET, Out, fail, friendly

__all__ = ["gains", "EPILOG"]

EPILOG = """Examples:

  fieldscout gains --field radial-gaussian --level 0.5 --speed 0.02

  fieldscout gains --field hills --level 0.9 --speed 0.015 --band 0.87 0.93

  fieldscout gains --field radial-gaussian --ascent --region 0.2 0.8 --speed 1

  fieldscout gains --field hills --ascent --region 0.45 0.98 --box -0.9 1.3 -1.3 1.2 --speed 0.015

  fieldscout gains --field twin-peaks --ascent --start 1.5 0.5 --speed 0.25

Bounds are taken on a 401 x 401 grid and refined with scipy (a few seconds). docs/theory.md explains
the results and where our reading of the paper differs from its text."""


def _g(v, fmt=".4g") -> str:
    if v is None:
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return format(v, fmt)


def _bounds_table(b) -> Padding:
    t = Table(box=None, pad_edge=False, show_header=False)
    t.add_column(style="bold")
    t.add_column(justify="right")
    t.add_column(style="dim")
    t.add_row("M̄", _g(b.M_bar), "inf |∇f| (the theorems' M̄)")
    t.add_row("M max", _g(b.M_max), "sup |∇f|")
    t.add_row("κ̄f", _g(b.kappa_f_bar), "sup |κf|, isoline curvature")
    t.add_row("κ̄g", _g(b.kappa_g_bar), "sup |κg|, gradient-line curvature")
    return Padding(t, (0, 0, 0, 2))


def _yes(ok: bool) -> str:
    return "[green]holds[/green]" if ok else "[red]does not hold[/red]"


def _point(option: str, given) -> tuple[float, float] | None:
    """``(x, y)`` from an option's two words, or a clear failure naming the word that is not a
    finite number (typer's own message does not say which)."""
    if given is None:
        return None
    xy = []
    for word in given:
        try:
            v = float(word)
        except ValueError:
            hint = f" (two numbers with a space between: {option} {word.replace(',', ' ')})" if "," in word else ""
            fail(f"{option} X Y: {word!r} is not a number{hint}.")
        if not math.isfinite(v):
            fail(f"{option} X Y: {word!r} is not a finite number.")
        xy.append(v)
    return xy[0], xy[1]


def _print_isoline(out: Out, name: str, r, start=None) -> None:
    t, rig = r.tube, r.rigorous_tube
    out.print(f"[bold]Isoline gains[/bold] for {name}, level {r.level:g}, speed {r.speed:g} (law 20, Theorem 2)")
    out.print(f"\n  [bold cyan]follow(level={r.level:g}, K1={r.K1:.4g}, K2={r.K2:.4g})[/bold cyan]\n")
    near = f" near the contour closest to ({start[0]:g}, {start[1]:g})" if start is not None else ""
    out.print(f"bounds over the band {r.band_low:.4g} <= f <= {r.band_high:.4g}{near}:")
    out.print(_bounds_table(r.bounds))
    out.print("what Theorem 2 then promises:")
    out.print(f"  P > 0 for 0 < K1 < {t.K1_max:.4g}; this K1 gives the largest λmin(P) = {t.lambda_min:.4g}")
    for label, tube in (("paper's constants", t), ("rigorous constants", rig)):
        out.print(f"  {label}: {_yes(tube.valid)} at speed {r.speed:g} (needs v < {tube.max_speed:.4g})")
        if tube.valid:
            out.print(f"    starts with |((Y - fd)/v, φ)| <= {tube.start_radius:.3g} end in the tube "
                      f"√((Y - fd)² + φ²) <= {tube.radius:.4g}, with |Y - fd| <= {tube.value_radius:.4g}")  # fmt: skip
    if r.bias is not None:
        b = r.bias
        out.print(f"Corollary 1 (radial field): settles on r* = {b.r_star:.5g} reading {b.settled_value:.5g} "
                  f"(bias {b.bias:+.3g}); {'stable' if b.stable else 'not stable'} (K2 >= {b.K2_min:.3g})")  # fmt: skip
    if not r.bounds_cover_motion:
        out.print(f"[yellow]note[/yellow]: the band is narrower than v π/2 = {r.speed * math.pi / 2:.3g}: the sensor "
                  "may read values outside it, where the bounds were not taken")  # fmt: skip


def _print_ascent(out: Out, name: str, region, r) -> None:
    g, rig = r.gains, r.rigorous_gains
    verb = "Ascent" if g.direction == "ascend" else "Descent"
    out.print(f"[bold]{verb} gains[/bold] for {name}, {region}, "
              f"speed {r.speed:g}, β = {r.beta:g} (law 27, Theorem 3, eq. 29)")  # fmt: skip
    out.print(f"\n  [bold cyan]{g.direction}(K1={r.K1:.4g}, K2={r.K2:.4g})[/bold cyan]\n")
    out.print("bounds over the region:")
    out.print(_bounds_table(r.bounds))
    out.print("what Theorem 3 then promises:")
    sign = "Y' >=" if g.direction == "ascend" else "Y' <= -"
    for label, res in (("paper's margin", g), ("rigorous margin (moving edge)", rig)):
        out.print(f"  {label}: {_yes(res.valid)} (K1 > {res.K1_min:.4g} needed, margin {res.margin:.4g})")
        if res.valid:
            out.print(f"    {sign} β v M̄ = {res.rate:.4g} after at most {_g(res.T_max)} s while the sensor stays in "
                      f"the region; it moves at most {_g(res.drift)} before that")  # fmt: skip
    out.print("  starts heading with φ in (-π/2, 0) (paper angles (3π/2, 2π)) are not covered")
    if r.limit_radius is not None:
        out.print(f"Corollary 3 (radial extremum): ends circling it at radius v/K1 = {r.limit_radius:.4g}")


@friendly("gains")
def gains(
    field: str = typer.Option(..., "--field", "-f", help="a catalogue field (see `fieldscout fields`)"),
    level: float = typer.Option(None, "--level", "-l", help="isoline gains: the level to follow"),
    ascent: bool = typer.Option(False, "--ascent", help="ascent gains (needs --region or --box)"),
    descent: bool = typer.Option(False, "--descent", help="descent gains (needs --region or --box)"),
    speed: float = typer.Option(1.0, "--speed", "-v", help="the vehicle's speed"),
    band: tuple[float, float] = typer.Option(None, "--band", metavar="LOW HIGH",
                                             help="isoline: take the bounds over LOW <= f <= HIGH"),
    region: tuple[float, float] = typer.Option(None, "--region", metavar="LOW HIGH",
                                               help="ascent: the level band LOW <= f <= HIGH to climb through"),
    box: tuple[float, float, float, float] = typer.Option(None, "--box", metavar="XMIN XMAX YMIN YMAX",
                                                          help="ascent: restrict the region to this box"),
    start: tuple[str, str] = typer.Option(None, "--start", metavar="X Y",
                                              help="the robot's start: ascent, bounds over the climb from there "
                                                   "(no --region/--box needed); isoline, over the contour nearest it"),
    beta: float = typer.Option(0.5, "--beta", help="ascent: the guaranteed fraction of v M̄ (0 < β < 1)"),
    K1: float = typer.Option(None, "--K1", help="use this K1 instead of the recommended one"),
    full: bool = typer.Option(False, "--full", help="print every number of the theory module's result"),
    quiet: bool = QUIET,
    as_json: bool = JSON,
) -> None:
    """Recommended gains for a known field, the bounds they rest on and what the theorems promise."""
    out = Out(quiet, as_json)
    start = _point("--start", start)
    if (level is not None) + ascent + descent != 1:
        fail("say which gains: --level L (isoline), or --ascent or --descent with --region LOW HIGH and/or --box.")
    fld = F.load(field)
    if level is not None:
        if region is not None or box is not None:
            fail("--region and --box go with --ascent/--descent; for an isoline use --band LOW HIGH.")
        half = None
        if band is not None:
            low, high = band
            if not low < level < high:
                fail(f"--band LOW HIGH must hold the level: {low:g} < {level:g} < {high:g} is false.")
            half = max(level - low, high - level)
        with out.status("Bounding the field's geometry near the level"):
            r = th.recommend_isoline_gains(fld, level, speed, band=half, K1=K1, start=start)
        data = {"kind": "isoline", "field": field, **({"start": list(start)} if start else {}), **r.to_dict()}
        out.json(data)
        if out.talks:
            out.print(str(r)) if full else _print_isoline(out, field, r, start)
        return
    if region is None and box is None and start is None:
        fail("ascent gains need a region free of critical points: --region LOW HIGH (a level band below the "
             "peak) and/or --box XMIN XMAX YMIN YMAX, or the robot's start --start X Y.")  # fmt: skip
    if region is not None:
        where = th.LevelBand(region[0], region[1], box=box)
    else:
        where = F.Box(*box) if box is not None else None
    direction = "ascend" if ascent else "descend"
    with out.status("Bounding the field's geometry over the region"):
        r = th.recommend_ascent_gains(fld, where, speed, beta, K1=K1, direction=direction, start=start)
    out.json({"kind": direction, "field": field, **({"start": list(start)} if start else {}), **r.to_dict()})
    if out.talks:
        out.print(str(r)) if full else _print_ascent(out, field, _describe(where, start), r)


def _describe(where, start=None) -> str:
    if start is not None:
        within = f" within {_describe(where)}" if where is not None else ""
        return f"the climb from ({start[0]:g}, {start[1]:g}){within}"
    box = where.box if isinstance(where, th.LevelBand) else where
    inside = f"[{box.xmin:g}, {box.xmax:g}] x [{box.ymin:g}, {box.ymax:g}]" if box is not None else ""
    if isinstance(where, th.LevelBand):
        return f"band {where.low:g} <= f <= {where.high:g}" + (f" in {inside}" if inside else "")
    return f"the box {inside}"
