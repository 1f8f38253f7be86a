"""Scenario files: a field, a vehicle, a sensor, a mission and where the robots start, in TOML.

```python
from fieldscout import scenario

sc = scenario.load("examples/hills_peaks.toml")   # ScenarioError names the key and its line
result = sc.run()                                 # a Trajectory (one robot) or a BatchResult
```

The format is in docs/scenarios.md; the schema in `fieldscout.scenario.models`. Paths in a
scenario (a mission ``file``, a raster ``file``) are relative to the scenario file.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
from pydantic import ValidationError

from ..errors import (
    FieldError,
    FieldNotFoundError,
    MissingDependencyError,
    MissionError,
    ScenarioError,
    did_you_mean,
)
from ._errors import from_validation, scenario_error
from ._toml import string_start_line
from .models import Grid, RandomStarts, Ring, ScenarioSpec
from .sources import load_raster

__all__ = ["Scenario", "load", "loads", "ScenarioSpec", "default_record", "from_validation", "scenario_error"]

#: samples kept in memory for pictures of a batch, over all robots (sets the default stride)
SAMPLE_BUDGET = 1_000_000


def load(path) -> Scenario:
    """Read and check a scenario file (`ScenarioError` on a bad key or value, `MissionError`
    on a bad mission, `FileNotFoundError` if there is no such file)."""
    path = Path(path)
    raw = path.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise ScenarioError(f"the file is not UTF-8 text (byte {exc.start})", file=str(path), line=line) from None
    return loads(text, file=str(path), base=path.parent)


def loads(text: str, *, file: str | None = None, base=None) -> Scenario:
    """Check scenario ``text``; relative paths are taken from ``base`` (default: the cwd)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        line = getattr(exc, "lineno", None)
        if line is None:
            m = re.search(r"at line (\d+)", msg)
            line = int(m.group(1)) if m else None
        raise ScenarioError(f"not valid TOML: {msg}", file=file, line=line) from None
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise from_validation(exc, file=file, text=text, data=data) from None
    sc = Scenario(spec=spec, text=text, file=file, base=Path(base) if base is not None else Path.cwd())
    sc.check()
    return sc


def default_record(n_robots: int, n_steps: int) -> int:
    """Stride that keeps about `SAMPLE_BUDGET` samples over all robots (1 for small runs)."""
    return max(1, math.ceil(n_robots * (n_steps + 1) / SAMPLE_BUDGET))


@dataclass
class Scenario:
    """A checked scenario: ``spec`` (the validated tables), ready to build and run."""

    spec: ScenarioSpec
    text: str = ""
    file: str | None = None
    base: Path = Path(".")

    def _err(self, message: str, *key_path) -> ScenarioError:
        return scenario_error(message, file=self.file, text=self.text, key_path=key_path)

    @property
    def title(self) -> str:
        return self.spec.title or (Path(self.file).stem if self.file else "scenario")

    def check(self) -> None:
        """Build everything once, so that every error shows before anything runs."""
        _ = self.field, self.program, self.starts
        self.params()

    # --- the parts ----------------------------------------------------------------------
    @cached_property
    def field(self):
        """The field, moving as ``[field.motion]`` says if the file has one."""
        from .. import fields
        from ..errors import ConfigurationError

        base, m = self._source_field(), self.spec.field.motion
        if m is None:
            return base
        try:
            if m.kind == "advected":
                return fields.Advected(base, velocity=m.velocity)
            if m.kind == "rotating":
                return fields.Rotating(base, rate=m.rate, center=m.center or (0.0, 0.0))
            return fields.Pulsing(base, amplitude=m.amplitude, period=m.period, phase=m.phase or 0.0)
        except (ConfigurationError, FieldError) as exc:
            raise self._err(f"field.motion: {exc}", "field", "motion") from None

    def _source_field(self):
        from .. import fields
        from ..errors import ConfigurationError

        fs = self.spec.field
        if fs.puff is not None:
            p = fs.puff
            try:
                return fields.Puff(mass=p.mass, diffusivity=p.diffusivity, wind=p.wind, center=p.center, age=p.age,
                                   bounds=fs.bounds, name=fs.label or "puff")  # fmt: skip
            except (ConfigurationError, FieldError) as exc:
                raise self._err(f"field.puff: {exc}", "field", "puff") from None
        if fs.name is not None:
            try:
                return fields.load(fs.name)
            except FieldNotFoundError as exc:
                raise self._err(str(exc), "field", "name") from None
        if fs.expression is not None:
            try:
                return fields.Expression(fs.expression, bounds=fs.bounds, name=fs.label or "expression",
                                         units=fs.units)  # fmt: skip
            except FieldError as exc:
                raise self._err(f"field.expression: {exc}", "field", "expression") from None
        try:
            path = self.base / fs.file
            if path.suffix.lower() in (".npz", ".npy") and fs.variable is None and fs.crs is None and \
                    fs.source_crs is None:  # fmt: skip
                return load_raster(path, fs)
            if fs.values or fs.x or fs.y or fs.extent:
                raise FieldError("values, x, y and extent are for .npz/.npy rasters; a GeoTIFF or NetCDF file "
                                 "says its own axes (use variable, band, crs)")  # fmt: skip
            kw = {k: getattr(fs, k) for k in ("variable", "crs", "source_crs", "time", "resampling", "units",
                                             "precision") if getattr(fs, k) is not None}  # fmt: skip
            return fields.open(path, band=fs.band or 1, name=fs.label, **kw)
        except (OSError, FieldError, ValueError, MissingDependencyError) as exc:
            why = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            raise self._err(f"field.file {fs.file!r}: {why}", "field", "file") from None

    @property
    def robot(self):
        """The vehicle and sensor, with the speed and rate the file does not give made for the
        domain (`fieldscout.defaults.RobotDefaults`: ``describe()`` says which and why)."""
        from ..defaults import RATE_RULE, SPEED_RULE, RobotDefaults, default_rate, default_speed
        from ..sensor import PointSensor
        from ..vehicle import Unicycle

        v, s, box = self.spec.vehicle, self.spec.sensor, self.domain
        chosen = {}
        speed, rate = v.speed, s.rate
        if speed is None:
            speed, chosen["speed"] = default_speed(box), SPEED_RULE
        if rate is None:
            rate, chosen["rate"] = default_rate(box, speed), RATE_RULE
        return RobotDefaults(
            vehicle=Unicycle(speed=speed, max_turn_rate=v.max_turn_rate),
            sensor=PointSensor(rate=rate, noise_std=s.noise_std, bias=s.bias, dropout=s.dropout, quantum=s.quantum,
                               seed=s.seed),
            diagonal=box.diagonal, xy_units=getattr(self.field, "xy_units", None), chosen=chosen,
        )  # fmt: skip

    @property
    def vehicle(self):
        return self.robot.vehicle

    @property
    def sensor(self):
        return self.robot.sensor

    @property
    def estimator(self):
        from ..estimators import BackwardDifference, LeastSquaresSlope

        e = self.spec.estimator
        if e.kind == "least-squares":
            return LeastSquaresSlope(window=e.window or 5)
        return BackwardDifference()

    @property
    def domain(self):
        from ..fields import Box

        d = self.spec.run.domain
        return Box(*d) if d is not None else self.field.bounds

    @cached_property
    def mission_text(self) -> str:
        m = self.spec.mission
        if m.text is not None:
            return m.text
        path = self.base / m.file
        try:
            return path.read_text(encoding="utf-8-sig")
        except OSError as exc:
            raise self._err(f"mission.file {m.file!r}: {exc.strerror or exc}", "mission", "file") from None

    @property
    def mission_file(self) -> str:
        """The name mission errors carry: the ``.mdl`` path, or the scenario file."""
        m = self.spec.mission
        return str(self.base / m.file) if m.file is not None else (self.file or "<scenario>")

    @cached_property
    def program(self):
        """The compiled mission (a `MissionError` points into the .mdl file, or into the
        scenario file's lines for an inline ``text``)."""
        from ..mdl import compile_plan, parse

        try:
            return compile_plan(parse(self.mission_text, file=self.mission_file))
        except MissionError as exc:
            raise self._shift(exc) from None

    def _shift(self, exc: MissionError) -> MissionError:
        if self.spec.mission.text is None or exc.line is None:
            return exc
        at = string_start_line(self.text, ("mission", "text"))
        if at is None:
            return exc
        line0, col0 = at
        col = exc.column + (col0 - 1 if exc.line == 1 else 0) if exc.column else exc.column
        message = re.sub(r"\bline (\d+)", lambda m: f"line {int(m.group(1)) + line0 - 1}", exc.message)
        return type(exc)(message, file=exc.file, line=exc.line + line0 - 1, column=col,
                         source_line=exc.source_line, expected=exc.expected)  # fmt: skip

    @cached_property
    def starts(self) -> np.ndarray:
        """``(N, 3)`` start poses."""
        run = self.spec.run
        if run.start is not None:
            out, key = np.array([run.start], dtype=float), ("run", "start")
        elif isinstance(run.starts, list):
            out, key = np.array(run.starts, dtype=float), ("run", "starts")
        else:
            out, key = self._generate(run.starts), ("run", "starts")
        box = self.domain
        inside = box.contains(out[:, :2])
        if not inside.all():
            i = int(np.argmin(inside))
            raise self._err(
                f"{'.'.join(key)}: robot {i} starts at ({out[i, 0]:.4g}, {out[i, 1]:.4g}), outside the domain "
                f"{list(box.as_tuple())}", *key,
            )  # fmt: skip
        return out

    def _generate(self, g) -> np.ndarray:
        rng = np.random.default_rng(g.seed)
        if isinstance(g, Ring):
            a = g.phase + 2 * np.pi * np.arange(g.n) / g.n
            x, y = g.center[0] + g.radius * np.cos(a), g.center[1] + g.radius * np.sin(a)
            offsets = {"tangent": np.pi / 2, "outward": 0.0, "inward": np.pi}
            if g.heading == "random":
                th = rng.uniform(-np.pi, np.pi, g.n)
            elif isinstance(g.heading, str):
                th = a + offsets[g.heading]
            else:
                th = np.full(g.n, float(g.heading))
            return np.column_stack([x, y, th])
        box = g.box or self.domain.as_tuple()
        if isinstance(g, Grid):
            xs = box[0] + (np.arange(g.nx) + 0.5) * (box[1] - box[0]) / g.nx
            ys = box[2] + (np.arange(g.ny) + 0.5) * (box[3] - box[2]) / g.ny
            X, Y = np.meshgrid(xs, ys)
            x, y = X.ravel(), Y.ravel()
        else:
            assert isinstance(g, RandomStarts)
            x, y = rng.uniform(box[0], box[1], g.n), rng.uniform(box[2], box[3], g.n)
        th = rng.uniform(-np.pi, np.pi, len(x)) if g.heading == "random" else np.full(len(x), float(g.heading))
        return np.column_stack([x, y, th])

    def with_run(self, **changes) -> Scenario:
        """A copy with keys of ``[run]`` changed (``duration=10``), checked like the file's."""
        from .models import RunSpec

        try:
            old = self.spec.run
            run = RunSpec.model_validate({**{k: getattr(old, k) for k in old.model_fields_set}, **changes})
        except ValidationError as exc:
            first = exc.errors(include_url=False)[0]
            where = ".".join(str(p) for p in first["loc"])
            raise ScenarioError(f"run.{where}: {first['msg']}", file=self.file) from None
        sc = Scenario(spec=self.spec.model_copy(update={"run": run}), text=self.text, file=self.file, base=self.base)
        sc.check()
        return sc

    @property
    def n_robots(self) -> int:
        return len(self.starts)

    @property
    def n_steps(self) -> int:
        return max(1, round(self.spec.run.duration * self.sensor.rate))

    def params(self) -> dict:
        """The mission's ``let`` overrides, checked against the mission and the robot count."""
        given = self.spec.mission.params
        names = list(self.program.param_names)
        for k, v in given.items():
            if k not in names:
                raise self._err(
                    f"mission.params: the mission has no let constant {k!r}{did_you_mean(k, names)}; "
                    f"it has: {', '.join(names) or 'none'}", "mission", "params", k,
                )  # fmt: skip
            if isinstance(v, list) and len(v) != self.n_robots:
                raise self._err(
                    f"mission.params.{k}: a list gives one value per robot: {self.n_robots} needed, got {len(v)}",
                    "mission", "params", k,
                )  # fmt: skip
        return {k: (np.asarray(v, dtype=float) if isinstance(v, list) else float(v)) for k, v in given.items()}

    @property
    def record(self):
        r = self.spec.run.record
        return r if r is not None else default_record(self.n_robots, self.n_steps)

    # --- running ----------------------------------------------------------------------------
    def run(self, *, progress: bool = False, threads: int | None = None):
        """Run it: a `Trajectory` for one robot, a `BatchResult` for several."""
        from ..sim import simulate, simulate_batch

        r = self.spec.run
        common = dict(vehicle=self.vehicle, sensor=self.sensor, duration=r.duration, estimator=self.estimator,
                      domain=self.domain, on_exit=r.on_exit, on_no_data=r.on_no_data)  # fmt: skip
        params = self.params()
        if self.n_robots == 1:
            one = {k: (float(v[0]) if isinstance(v, np.ndarray) else v) for k, v in params.items()}
            return simulate(self.field, self.program.plan, start=tuple(self.starts[0]), params=one, **common)
        return simulate_batch(self.field, self.program.plan, starts=self.starts, params=params, record=self.record,
                              threads=threads or r.threads, progress=progress, **common)  # fmt: skip
