"""Sweep files: a scenario plus a ``[sweep]`` table of axes to vary, checked like scenarios.

A sweep file is a scenario file (docs/scenarios.md) with one more table::

    [sweep]
    seed = 7                      # the sweep's seed: every robot's noise derives from it
    robots_per_task = 500         # a point's robots are cut into tasks of at most this many
    [sweep.grid]                  # the full grid over these axes (or [[sweep.points]])
    K1 = [0.5, 1, 2]              # a `let` constant of the mission
    sensor.noise_std = [0, 0.02]  # a key of [vehicle], [sensor], [estimator] or [run]
    seed = [0, 1]                 # replicates: other noise, same everything else

Each point of the sweep is a scenario (the file's tables with the point's values put in) and is
validated as one, before anything runs; errors name the axis and its line in the file.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import Field, ValidationError, model_validator

from ..errors import ScenarioError, did_you_mean
from ..scenario import Scenario, from_validation, scenario_error
from ..scenario.models import ScenarioSpec, _Strict

__all__ = ["SweepTable", "Sweep", "Task", "load", "loads", "AXIS_KEYS"]

#: axes that are keys of the scenario's tables (a `let` constant is named bare: ``K1``)
AXIS_KEYS = (
    "vehicle.speed", "vehicle.max_turn_rate", "sensor.rate", "sensor.noise_std", "sensor.bias", "sensor.dropout",
    "sensor.quantum", "estimator.window", "run.duration", "field", "starts", "seed",
)  # fmt: skip
#: robots of one point in one task unless ``robots_per_task`` says otherwise
DEFAULT_TASK_ROBOTS = 4096
#: tasks smaller than this (robots x periods; ~1 s of one core) travel together in one Dask task:
#: Dask's handling of a task costs ~20 ms of CPU in the client and the worker
DEFAULT_MIN_TASK_STEPS = 4_000_000


class SweepTable(_Strict):
    """``[sweep]``: the axes (``grid`` or ``points``), the seed, how work is cut."""

    seed: Annotated[int, Field(ge=0)] = 0
    grid: dict[str, Any] | None = None
    points: list[dict[str, Any]] | None = None
    robots_per_task: Annotated[int, Field(ge=1)] = DEFAULT_TASK_ROBOTS
    min_task_steps: Annotated[int, Field(ge=0)] = DEFAULT_MIN_TASK_STEPS
    samples: Annotated[int, Field(ge=0)] = 0
    metric: str = "path_length"

    @model_validator(mode="after")
    def _axes(self):
        if (self.grid is None) == (self.points is None):
            raise ValueError("give exactly one of [sweep.grid] (every combination of the axes' values) or "
                             "[[sweep.points]] (a list of points)")  # fmt: skip
        if self.points is not None and not self.points:
            raise ValueError("points is empty")
        return self


def _flatten(d: dict, prefix: tuple = ()) -> dict[tuple, Any]:
    """``{"sensor": {"noise_std": v}}`` -> ``{("sensor", "noise_std"): v}`` (TOML dotted keys);
    a ``field`` or ``starts`` table is one value."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict) and not (not prefix and k in ("field", "starts")):
            out.update(_flatten(v, (*prefix, k)))
        else:
            out[(*prefix, k)] = v
    return out


@dataclass(frozen=True)
class Task:
    """One unit of work: robots ``lo .. hi-1`` of point ``point`` (a whole `simulate_batch` call)."""

    point: int
    part: int
    lo: int
    hi: int
    data: dict = field(repr=False)  # the point's scenario tables
    base: str = "."
    file: str | None = None
    seed: int = 0  # the sweep's seed
    point_seed: int = 0  # the point's value of the ``seed`` axis
    samples: int = 0
    columns: dict = field(default_factory=dict)  # the point's axis values, as columns
    agent_steps: int = 0  # robots x periods: the work it is

    @property
    def name(self) -> str:
        return f"point={self.point:05d}/part-{self.part:05d}"


@dataclass
class Sweep:
    """A checked sweep: the scenario's tables, the axes and the list of points."""

    data: dict
    table: SweepTable
    axes: dict[str, list]  # axis -> its values (grid) or each point's value (points)
    points: list[dict[str, Any]]
    text: str = ""
    file: str | None = None
    base: Path = Path(".")
    lines: dict[str, tuple] = field(default_factory=dict)  # axis -> key path in the file
    _scenarios: dict = field(default_factory=dict, repr=False)

    @property
    def title(self) -> str:
        return self.data.get("title") or (Path(self.file).stem if self.file else "sweep")

    @property
    def spec_hash(self) -> str:
        """Identifies what the sweep computes (its tables and points), not how it is split."""
        keep = {"data": self.data, "points": self.points, "seed": self.table.seed, "samples": self.table.samples}
        return hashlib.sha256(json.dumps(keep, sort_keys=True, default=str).encode()).hexdigest()[:16]

    def _err(self, message: str, *key_path) -> ScenarioError:
        return scenario_error(message, file=self.file, text=self.text, key_path=key_path)

    def point_data(self, i: int, *, lets: bool = True) -> dict:
        """The scenario tables of point ``i`` (the file's, with the point's values put in;
        without its ``let`` values if not ``lets``)."""
        d = copy.deepcopy(self.data)
        for axis, value in self.points[i].items():
            if axis == "seed" or (not lets and axis not in AXIS_KEYS):
                continue
            if axis == "field":
                d["field"] = {"name": value} if isinstance(value, str) else dict(value)
            elif axis == "starts":
                run = d.setdefault("run", {})
                run.pop("start", None)
                run["starts"] = value
            elif "." in axis:
                table, key = axis.split(".", 1)
                d.setdefault(table, {})[key] = value
            else:
                d.setdefault("mission", {}).setdefault("params", {})[axis] = value
        return d

    def scenario(self, i: int) -> Scenario:
        """Point ``i`` as a checked `Scenario`."""
        if i not in self._scenarios:
            self._scenarios[i] = _point_scenario(self.point_data(i), self.file, self.base, self.text)
        return self._scenarios[i]

    def columns(self, i: int) -> dict[str, Any]:
        """Point ``i``'s axis values as table columns (a field by its name, a start set by its
        index among the axis' values)."""
        out = {}
        for axis, value in self.points[i].items():
            if axis == "field":
                out[axis] = value if isinstance(value, str) else (value.get("label") or value.get("file")
                                                                  or value.get("name") or "expression")  # fmt: skip
            elif axis == "starts":
                out[axis] = _index_of(self.axes["starts"], value)
            elif axis == "seed":
                out[axis] = int(value)
            else:
                out[axis] = float(value)
        return out

    def tasks(self) -> list[Task]:
        """Every task of the sweep, point by point."""
        out = []
        per = self.table.robots_per_task
        for i in range(len(self.points)):
            sc = self.scenario(i)
            n, periods = sc.n_robots, sc.n_steps
            seed = int(self.points[i].get("seed", 0))
            for part, lo in enumerate(range(0, n, per)):
                hi = min(n, lo + per)
                out.append(Task(point=i, part=part, lo=lo, hi=hi, data=self.point_data(i), base=str(self.base),
                                file=self.file, seed=self.table.seed, point_seed=seed, samples=self.table.samples,
                                columns=self.columns(i), agent_steps=(hi - lo) * periods))  # fmt: skip
        return out


def _index_of(values: list, value) -> int:
    for j, v in enumerate(values):
        if v == value:
            return j
    return -1


def _point_scenario(data: dict, file, base, text: str) -> Scenario:
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise from_validation(exc, file=file, text=text, data=data) from None
    sc = Scenario(spec=spec, text=text, file=file, base=Path(base))
    sc.check()
    return sc


def load(path) -> Sweep:
    """Read and check a sweep file (`ScenarioError` naming the key and its line)."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"the file is not UTF-8 text (byte {exc.start})", file=str(path)) from None
    return loads(text, file=str(path), base=path.parent)


def loads(text: str, *, file: str | None = None, base=None) -> Sweep:
    """Check sweep ``text``; relative paths are taken from ``base`` (default: the cwd)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"not valid TOML: {exc}", file=file, line=getattr(exc, "lineno", None)) from None
    base = Path(base) if base is not None else Path.cwd()
    if "sweep" not in data:
        raise ScenarioError("a sweep file needs a [sweep] table with [sweep.grid] or [[sweep.points]] "
                            "(without one it is a scenario: `fieldscout run`)", file=file)  # fmt: skip
    raw = data.pop("sweep")
    try:
        table = _SweepOnly.model_validate({"sweep": raw}).sweep
    except ValidationError as exc:
        raise from_validation(exc, file=file, text=text, data={"sweep": raw}, tables={("sweep",): SweepTable}) from None
    if data.get("sensor", {}).get("seed") is not None:
        raise scenario_error("a sweep's robots take their noise from [sweep] seed and the seed axis: remove "
                             "sensor.seed", file=file, text=text, key_path=("sensor", "seed"))  # fmt: skip
    sweep = _expand(data, table, text, file, base)
    # the tables themselves first (their errors point at their own lines), then the axes' names
    names = list(_point_scenario(sweep.point_data(0, lets=False), file, base, text).program.param_names)
    for axis, key in sweep.lines.items():
        if axis not in AXIS_KEYS and axis not in names:
            raise sweep._err(
                f"unknown axis {axis!r}{did_you_mean(axis, [*AXIS_KEYS, *names])}: an axis is a let constant of "
                f"the mission ({', '.join(names) or 'it has none'}) or one of {', '.join(AXIS_KEYS)}", *key,
            )  # fmt: skip
    for i, point in enumerate(sweep.points):
        _check_point(sweep, i, point)
    return sweep


class _SweepOnly(_Strict):
    sweep: SweepTable


def _expand(data, table: SweepTable, text, file, base) -> Sweep:
    if table.grid is not None:
        flat = _flatten(table.grid)
        axes, lines = {}, {}
        for key, values in flat.items():
            name = ".".join(key)
            lines[name] = ("sweep", "grid", *key)
            if not isinstance(values, list) or not values:
                raise scenario_error(f"sweep.grid.{name}: an axis is a non-empty list of values, got {values!r}",
                                     file=file, text=text, key_path=lines[name])  # fmt: skip
            axes[name] = values
        points = [dict(zip(axes, combo, strict=True)) for combo in itertools.product(*axes.values())]
    else:
        flats = [{".".join(k): v for k, v in _flatten(p).items()} for p in table.points]
        first = list(flats[0])
        lines = {name: ("sweep", "points", *name.split(".")) for name in first}
        for j, p in enumerate(flats):
            if set(p) != set(first):
                raise scenario_error(
                    f"sweep.points[{j}] gives {sorted(p)}, the first point {sorted(first)}: every point gives "
                    "the same axes", file=file, text=text, key_path=("sweep", "points"),
                )  # fmt: skip
        points = flats
        axes = {name: _distinct([p[name] for p in flats]) for name in first}
    return Sweep(data=data, table=table, axes=axes, points=points, text=text, file=file, base=base, lines=lines)


def _distinct(values: list) -> list:
    out = []
    for v in values:
        if _index_of(out, v) < 0:
            out.append(v)
    return out


def _check_point(sweep: Sweep, i: int, point: dict) -> None:
    """Point ``i`` must be a valid scenario; a bad value is reported at its axis' line."""
    seed = point.get("seed", 0)
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise sweep._err(f"sweep seed axis: a seed is a non-negative integer, got {seed!r}", *sweep.lines["seed"])
    for axis, value in point.items():
        numeric = axis not in ("field", "starts", "seed")
        if numeric and (isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value)):
            raise sweep._err(f"sweep axis {axis}: values are finite numbers, got {value!r}", *sweep.lines[axis])
    try:
        sweep.scenario(i)
    except ScenarioError as exc:
        changed = [a for a in point if a != "seed"]
        where = next((a for a in changed if exc.key and exc.key.startswith(_table_key(a))), None)
        shown = ", ".join(f"{a} = {point[a]!r}" for a in changed)
        key = sweep.lines[where] if where else ("sweep",)
        raise sweep._err(f"sweep point {i} ({shown}): {exc.message}", *key) from None


def _table_key(axis: str) -> str:
    return {"field": "field", "starts": "run.starts"}.get(axis, axis if "." in axis else f"mission.params.{axis}")
